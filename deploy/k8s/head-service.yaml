# The address workers use: http://cafesim-head:7878 (same namespace). Inside the cluster only:
# the transport is plaintext, do not expose it with a LoadBalancer, NodePort or Ingress.
apiVersion: v1
kind: Service
metadata:
  name: cafesim-head
  labels:
    app.kubernetes.io/name: cafesim-head
    app.kubernetes.io/part-of: cafesim
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: cafesim-head
  ports:
    - name: grpc
      port: 7878
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
