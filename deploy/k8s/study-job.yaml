# A spacearm Monte-Carlo study as a Kubernetes Indexed Job: pod i (its
# JOB_COMPLETION_INDEX, 0-based) runs `--shard i/SHARDS`, the runs k of the
# study with k % SHARDS == i, into /study/shard-i on a shared volume. It
# always passes --resume: a pod that is retried (backoffLimitPerIndex) or
# evicted keeps the rows it had written and runs only the missing ones.
# deploy/k8s/merge-job.yaml combines the shards; deploy/k8s/run.sh applies
# both in order.
#
# Parameters: the env values below (SHARDS must equal `completions`), the
# image (one with the spacearm binary on its PATH and the study's files,
# robots/ and scenarios/, under its working directory) and the claim's size.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: spacearm-study
spec:
  accessModes: [ReadWriteMany]   # every pod of the Job writes its own shard folder on it
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: spacearm-study
spec:
  completionMode: Indexed
  completions: 8          # = SHARDS
  parallelism: 8          # pods at a time (at most completions)
  backoffLimitPerIndex: 3 # retries of one shard (Kubernetes 1.29+); the others go on
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: spacearm:latest
          command: ["sh", "-c"]
          args:
            - >-
              exec spacearm monte-carlo "$SCENARIO" --runs "$RUNS" --seed "$SEED" --threads "$THREADS"
              --shard "$JOB_COMPLETION_INDEX/$SHARDS" --resume --out "$STUDY_DIR/shard-$JOB_COMPLETION_INDEX"
          env:
            - {name: SCENARIO, value: scenarios/capture_study.yaml}
            - {name: RUNS, value: "1000"}
            - {name: SEED, value: "1"}
            - {name: SHARDS, value: "8"}
            - {name: THREADS, value: "4"}
            - {name: STUDY_DIR, value: /study}
          resources:
            requests: {cpu: "4", memory: 1Gi}
            limits: {memory: 2Gi}
          volumeMounts:
            - {name: study, mountPath: /study}
      volumes:
        - name: study
          persistentVolumeClaim: {claimName: spacearm-study}
