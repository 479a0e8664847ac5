# syntax=docker/dockerfile:1
# One image with both binaries, for deploy/k8s. Build from the repository root:
#   docker build -f deploy/container/Dockerfile -t registry.example.com/cafesim:0.1.0 .
# (Dockerfile.dockerignore next to this file keeps target/ and other local files out of the
# build context; it needs BuildKit, the default builder of current Docker.)
# The simulator's catalog and drive cycles are compiled into the binaries: nothing else to copy.

ARG RUST_VERSION=1
FROM rust:${RUST_VERSION}-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p cafesim-head -p cafesim-worker

FROM debian:bookworm-slim
COPY --from=build /src/target/release/cafesim /src/target/release/cafesim-worker /usr/local/bin/
# Not root. The uid matches runAsUser in deploy/k8s.
USER 65532:65532
WORKDIR /tmp
CMD ["/usr/local/bin/cafesim", "--help"]
