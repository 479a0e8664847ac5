# cafesim workers: one pod per node is the usual shape (set replicas to the number of nodes you
# give to cafesim and the CPU request to what a pod may use there). Slots = the pod's CPU limit.
# Scaling down or deleting a pod drains it: it finishes its running jobs, waits until the head has
# acknowledged their results, returns the rest and exits 0.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: cafesim-worker
  labels:
    app.kubernetes.io/name: cafesim-worker
    app.kubernetes.io/part-of: cafesim
spec:
  replicas: 4
  selector:
    matchLabels:
      app.kubernetes.io/name: cafesim-worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: cafesim-worker
        app.kubernetes.io/part-of: cafesim
    spec:
      # Time to drain: the longest job plus the acknowledgement of its result.
      terminationGracePeriodSeconds: 300
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      # Spread the workers, one per node where possible.
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: cafesim-worker
      containers:
        - name: worker
          image: registry.example.com/cafesim:0.1.0
          command: ["/usr/local/bin/cafesim-worker"]
          args:
            - --head
            - http://cafesim-head:7878
            - --token-file
            - /etc/cafesim/token/token
            - --slots
            - $(CAFESIM_SLOTS)
            - --name
            - $(POD_NAME)
          env:
            - name: CAFESIM_LOG
              value: info
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            # Whole CPUs of the limit, rounded up.
            - name: CAFESIM_SLOTS
              valueFrom:
                resourceFieldRef:
                  containerName: worker
                  resource: limits.cpu
                  divisor: "1"
          # Starting figures, not measured: a job is one vehicle simulated over its cycles.
          resources:
            requests:
              cpu: "4"
              memory: 1Gi
            limits:
              cpu: "4"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: token
              mountPath: /etc/cafesim/token
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: token
          secret:
            secretName: cafesim-token
            defaultMode: 0440
        - name: tmp
          emptyDir: {}
