# The volume the render pods write their shards to and the merge reads them from: every pod
# of the render job mounts it at once, so it must be ReadWriteMany (NFS, CephFS, a cloud
# file store). Apply it once, before render-job.yaml.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: nlcsg-out
  labels:
    app.kubernetes.io/name: nlcsg
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 20Gi
