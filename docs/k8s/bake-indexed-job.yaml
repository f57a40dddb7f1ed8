# berann-bake's tile jobs as a Kubernetes Indexed Job: an example (docs/bake_jobs.md), not a
# tested deployment. Four steps, each selected by its label berann/step, applied in order:
#
#   kubectl apply -f docs/k8s/bake-indexed-job.yaml -l berann/step=data    # the shared volume
#   kubectl apply -f docs/k8s/bake-indexed-job.yaml -l berann/step=plan
#   kubectl wait --for=condition=complete job/berann-bake-plan --timeout=30m
#   kubectl apply -f docs/k8s/bake-indexed-job.yaml -l berann/step=tiles
#   kubectl wait --for=condition=complete job/berann-bake-tiles --timeout=6h
#   kubectl apply -f docs/k8s/bake-indexed-job.yaml -l berann/step=merge
#   kubectl wait --for=condition=complete job/berann-bake-merge --timeout=1h
#
# The merge is a second Job, started only once the tile Job is complete: started earlier it
# would find manifests missing and refuse. If the tile Job fails (condition=failed), see which
# indexes failed in `kubectl describe job/berann-bake-tiles` and their pods' logs; deleting
# the Job and applying it again re-runs every index.
#
# The image: any image with berann-bake on PATH and Berann's routes/presets under its working
# directory (the bake reads routes/presets relative to it), here /opt/berann. Every pod mounts
# the same volume at /data, so the paths the plan records (/data/sources/...) are the same in
# each: the volume must be ReadWriteMany (NFS, CephFS, a cloud file store) when the pods run
# on several nodes. The plan step below bakes the synthetic default city; for real data, copy
# the inputs onto the volume and plan from them instead.
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: berann-bake-data
  labels:
    app.kubernetes.io/name: berann-bake
    berann/step: data
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client   # a class of the cluster's that offers ReadWriteMany
  resources:
    requests:
      storage: 20Gi
---
# Step 1: the inputs and the plan (its "jobs": N must equal the tile Job's completions).
apiVersion: batch/v1
kind: Job
metadata:
  name: berann-bake-plan
  labels:
    app.kubernetes.io/name: berann-bake
    berann/step: plan
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: berann-bake
    spec:
      restartPolicy: Never
      containers:
        - name: plan
          image: registry.example.org/berann/berann-bake:latest
          workingDir: /opt/berann
          command: ["/bin/sh", "-c"]
          args:
            - >-
              set -e;
              berann-bake synth --out /data/sources --seed 1 --buildings 3000;
              berann-bake plan --jobs 4 --plan /data/plan
              --osm /data/sources/city.osm --dem /data/sources/N43E006.hgt
              --route /data/sources/route.gpx --corridor-m 2000
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: berann-bake-data
---
# Step 2: the tile jobs, one pod per index 0..N-1 (N = "jobs" in /data/plan/plan.json). A
# job reads its OSM extract under /data/plan/extracts, not the OSM input (the DEM, the city
# models reaching its region, the route and the presets it does read).
apiVersion: batch/v1
kind: Job
metadata:
  name: berann-bake-tiles
  labels:
    app.kubernetes.io/name: berann-bake
    berann/step: tiles
spec:
  completionMode: Indexed
  completions: 4          # must equal "jobs" in /data/plan/plan.json
  parallelism: 4          # how many indexes run at once
  backoffLimit: 4         # retries over all indexes; on Kubernetes >= 1.29 rather
                          # backoffLimitPerIndex: 1 (a retry per index, the others go on)
  template:
    metadata:
      labels:
        app.kubernetes.io/name: berann-bake
    spec:
      restartPolicy: Never
      containers:
        - name: job
          image: registry.example.org/berann/berann-bake:latest
          workingDir: /opt/berann
          # The Job controller sets JOB_COMPLETION_INDEX itself in Indexed mode; it is named
          # here so that the $(...) in the command is plainly defined.
          env:
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          command: ["berann-bake", "job", "--plan", "/data/plan", "--job", "$(JOB_COMPLETION_INDEX)"]
          resources:
            requests:
              cpu: "1"
              memory: 2Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: berann-bake-data
---
# Step 3, after step 2 is complete (kubectl wait, above): the partial packs joined into
# /data/pack, byte-identical to a single-process bake of the same inputs. It refuses, naming
# the job, while any job's manifest (/data/plan/job_I/job.json) is missing; add
# "--allow-missing" to the command for a pack without those jobs' tiles.
apiVersion: batch/v1
kind: Job
metadata:
  name: berann-bake-merge
  labels:
    app.kubernetes.io/name: berann-bake
    berann/step: merge
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: berann-bake
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/berann/berann-bake:latest
          workingDir: /opt/berann
          command: ["berann-bake", "merge", "--plan", "/data/plan", "--out", "/data/pack"]
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: berann-bake-data
