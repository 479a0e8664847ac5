# The cafesim head: one replica (one head per study and data directory, never two), its store on
# a PersistentVolumeClaim that outlives the pod, the token from the Secret cafesim-token.
# A restarted or rescheduled pod resumes the study from the store.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: cafesim-head
  labels:
    app.kubernetes.io/name: cafesim-head
    app.kubernetes.io/part-of: cafesim
spec:
  replicas: 1
  serviceName: cafesim-head
  selector:
    matchLabels:
      app.kubernetes.io/name: cafesim-head
  template:
    metadata:
      labels:
        app.kubernetes.io/name: cafesim-head
        app.kubernetes.io/part-of: cafesim
    spec:
      # On SIGTERM the head stops dispatching, tells the workers to drain, flushes and exits.
      # It also exits when the study is over; the StatefulSet then starts it again.
      terminationGracePeriodSeconds: 300
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: head
          image: registry.example.com/cafesim:0.1.0
          command: ["/usr/local/bin/cafesim"]
          # Without --study the head resumes the study stored in /var/lib/cafesim or waits for
          # `cafesim submit` (through `kubectl port-forward`, see deploy/README.md). To start one
          # from a file instead, mount it from a ConfigMap and add "--study", "/path/study.toml".
          args:
            - head
            - --listen
            - 0.0.0.0:7878
            - --data
            - /var/lib/cafesim
            - --token-file
            - /etc/cafesim/token/token
          env:
            - name: CAFESIM_LOG
              value: info
          ports:
            - name: grpc
              containerPort: 7878
              protocol: TCP
          # Only checks that the port accepts connections.
          readinessProbe:
            tcpSocket:
              port: grpc
            periodSeconds: 10
          resources:
            # The store is sled with its default page cache (up to 1 GiB).
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/cafesim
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
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        # storageClassName: your-ssd-class
        resources:
          requests:
            storage: 10Gi
