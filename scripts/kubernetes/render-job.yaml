# A picture rendered by a Kubernetes Indexed Job: one pod per shard, each rendering shard
# JOB_COMPLETION_INDEX of `completions` (nlcsg reads the index; --shards must equal
# `completions`), writing it to a volume all pods share. When the job is complete, apply
# merge-job.yaml. See docs/cluster.md.
#
#   kubectl apply -f render-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/nlcsg-render
#   kubectl apply -f merge-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: nlcsg-render
  labels:
    app.kubernetes.io/name: nlcsg
    app.kubernetes.io/component: render
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  # A pod that fails is started again, up to twice per index; a shard is written under a
  # temporary name and renamed when whole, so a pod killed halfway leaves nothing to merge.
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: nlcsg
        app.kubernetes.io/component: render
    spec:
      restartPolicy: Never
      containers:
        - name: render
          # An image with the nlcsg binary on its PATH (built from this repository).
          image: registry.example.org/nlcsg:latest
          command:
            - nlcsg
            - render
            - palms
            - --width=16384
            - --height=16384
            - --spp=16
            - -D
            - count=100
            - --shard=auto
            - --shards=16
            - --threads=2
            - --no-progress
            - -o
            - /out/poster.png
          resources:
            requests:
              cpu: "2"
              memory: 4Gi
            limits:
              cpu: "2"
              memory: 4Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: nlcsg-out
