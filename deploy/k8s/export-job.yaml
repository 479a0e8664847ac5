# Writes results.csv into the head's volume. The store admits one process at a time, so stop the
# head first; the Job mounts the head's claim (data-cafesim-head-0). Not in kustomization.yaml, so
# set the image below to the one you deployed. Then:
#   kubectl scale statefulset cafesim-head --replicas=0
#   kubectl apply -f deploy/k8s/export-job.yaml
#   kubectl wait --for=condition=complete job/cafesim-export --timeout=30m
#   kubectl delete job cafesim-export
#   kubectl scale statefulset cafesim-head --replicas=1
#   kubectl cp cafesim-head-0:/var/lib/cafesim/results.csv ./results.csv
apiVersion: batch/v1
kind: Job
metadata:
  name: cafesim-export
  labels:
    app.kubernetes.io/name: cafesim-export
    app.kubernetes.io/part-of: cafesim
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: cafesim-export
        app.kubernetes.io/part-of: cafesim
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: export
          image: registry.example.com/cafesim:0.1.0
          command: ["/usr/local/bin/cafesim"]
          args:
            - export
            - --data
            - /var/lib/cafesim
            - --format
            - csv
            - --out
            - /var/lib/cafesim/results.csv
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/cafesim
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: data-cafesim-head-0
        - name: tmp
          emptyDir: {}
