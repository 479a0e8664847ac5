# Only worker pods may open connections to the head (operators use `kubectl port-forward`, which
# does not go through the pod network). Enforced only if the cluster's network plugin implements
# NetworkPolicy.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: cafesim-head
  labels:
    app.kubernetes.io/part-of: cafesim
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: cafesim-head
  policyTypes: ["Ingress"]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: cafesim-worker
      ports:
        - protocol: TCP
          port: 7878
