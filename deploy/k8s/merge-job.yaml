# Merges the shards of sweep-job.yaml into /results/merged (results.jsonl, cells.csv,
# sweep.json, map.png: the files a single-process sweep writes). Apply it after
#   kubectl wait --for=condition=complete job/biped-sweep --timeout=24h
apiVersion: batch/v1
kind: Job
metadata:
  name: biped-sweep-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: biped:latest
          command: ["/bin/sh", "-c"]
          args: ["exec biped sweep merge --out /results/merged /results/shard-*"]
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: biped-sweep-results }
