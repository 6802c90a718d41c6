# The paper's experiments (experiments/paper.toml) as a Kubernetes Indexed Job: the pod with
# completion index I runs shard I of N (= completions), 2 cores each, writing
# /results/shard-I on a shared volume. When the job completes, report from any pod or
# machine that mounts the volume:
#
#   onedemo report --manifest experiments/paper.toml --out /results/report /results/shard-*
#
# Build and push an image whose working directory is the repository root with `onedemo`
# (built with `--features mujoco`) on PATH, set `image` below, then:
#
#   kubectl apply -f deploy/k8s/paper-job.yaml
#
# A pod that fails is retried with the same index: finished runs are re-read, unfinished
# ones resume from their last checkpoint.
apiVersion: batch/v1
kind: Job
metadata:
  name: onedemo-paper
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 3
  maxFailedIndexes: 16
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/onedemo:latest
          workingDir: /onedemo
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec onedemo experiment
              --manifest experiments/paper.toml
              --shard "${JOB_COMPLETION_INDEX}/16"
              --threads 2
              --out "/results/shard-${JOB_COMPLETION_INDEX}"
          resources:
            requests:
              cpu: "2"
              memory: 8Gi
            limits:
              cpu: "2"
              memory: 8Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: onedemo-results
