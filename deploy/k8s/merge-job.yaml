# The merge of the study of deploy/k8s/study-job.yaml: combines
# /study/shard-0 ... /study/shard-<SHARDS-1> into /study/merged (runs.csv,
# summary.json, plots), identical to the same study run on one machine. It
# refuses shards that are missing or incomplete. Apply it once the study Job
# is complete (deploy/k8s/run.sh waits for it).
apiVersion: batch/v1
kind: Job
metadata:
  name: spacearm-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: spacearm:latest
          command: ["sh", "-c"]
          args:
            - >-
              set -- &&
              i=0 && while [ "$i" -lt "$SHARDS" ]; do set -- "$@" "$STUDY_DIR/shard-$i"; i=$((i + 1)); done &&
              exec spacearm merge "$@" --out "$STUDY_DIR/merged"
          env:
            - {name: SHARDS, value: "8"}   # = the study Job's completions
            - {name: STUDY_DIR, value: /study}
          volumeMounts:
            - {name: study, mountPath: /study}
      volumes:
        - name: study
          persistentVolumeClaim: {claimName: spacearm-study}
