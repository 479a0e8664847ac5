# kubectl apply -k deploy/k8s   (after creating the Secret cafesim-token, see secret.example.yaml)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
# namespace: cafesim
resources:
  - head-statefulset.yaml
  - head-service.yaml
  - worker-deployment.yaml
  - networkpolicy.yaml
# The image built from deploy/container/Dockerfile and pushed where the cluster can pull it. The
# manifests name a placeholder (example.com never resolves); set newName and newTag to yours.
images:
  - name: registry.example.com/cafesim
    newName: registry.example.com/cafesim
    newTag: "0.1.0"
