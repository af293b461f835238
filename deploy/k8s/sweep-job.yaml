# A biped sweep as a Kubernetes Indexed Job: one pod per shard. The Job controller sets
# JOB_COMPLETION_INDEX (0 … completions-1) in each pod; `biped sweep --shards N` reads it, so N
# must equal `completions`. Each shard writes /results/shard-INDEX; a retried pod rewrites the
# same files. Merge with merge-job.yaml once this Job is complete (see deploy/README.md).
apiVersion: batch/v1
kind: Job
metadata:
  name: biped-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: biped:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec biped sweep --shards 8 --jobs 2
              --preset paper --axis amp=0:0.03:16 --axis vdes=0.4:1.1:16 --duration 20
              --out /results/shard-$JOB_COMPLETION_INDEX
          resources:
            requests: { cpu: "2", memory: 256Mi }
            limits: { cpu: "2", memory: 512Mi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: biped-sweep-results }
