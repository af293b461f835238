# Storage every shard writes into and the merge reads (ReadWriteMany: pods on several nodes).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: biped-sweep-results
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
