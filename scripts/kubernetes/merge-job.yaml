# The merge that follows render-job.yaml: once that job is complete, merges its shards on the
# shared volume into the picture. It refuses, naming every missing shard and the command that
# renders it, if any is missing or of another render; then it writes nothing.
#
#   kubectl apply -f merge-job.yaml
#   kubectl logs job/nlcsg-merge
apiVersion: batch/v1
kind: Job
metadata:
  name: nlcsg-merge
  labels:
    app.kubernetes.io/name: nlcsg
    app.kubernetes.io/component: merge
spec:
  completions: 1
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: nlcsg
        app.kubernetes.io/component: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/nlcsg:latest
          command:
            - nlcsg
            - merge
            - -o
            - /out/poster.png
            - /out
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: nlcsg-out
