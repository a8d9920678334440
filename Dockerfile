# reachguard: multi-stage build. The build stage compiles the release binary;
# the runtime stage is debian-slim with the binary, the configuration and the
# prebuilt cell table, running as a non-root user (uid 10001).
#
#   docker build -t reachguard:latest .
#   docker run --rm -p 50051:50051 reachguard:latest
#
# gRPC and REST share port 50051 (h2c and HTTP/1.1).

# ---------------------------------------------------------------------------
# Build stage
# ---------------------------------------------------------------------------
FROM rust:1.95-bookworm AS build
WORKDIR /src

# 1. Dependencies only, cached until a manifest, the lock file, the build
#    script or the proto contract changes: the workspace manifests with stub
#    targets. Every target the manifests declare needs a file, or cargo
#    refuses the manifest; scripts/docker-stubs.sh writes them from the
#    manifests (nothing to keep in step by hand). build.rs and proto/ are
#    real: the build script compiles the proto with protox (no system protoc).
#    `.ci/run` replays this stage's COPY lines and RUN command outside Docker
#    (scripts/docker-deps-check.sh), so it cannot rot unnoticed.
COPY Cargo.toml Cargo.lock build.rs ./
COPY client/Cargo.toml client/Cargo.toml
COPY proto proto
COPY scripts/docker-stubs.sh scripts/docker-stubs.sh
RUN sh scripts/docker-stubs.sh \
    && cargo build --release --locked --bin reachguard \
    && sh scripts/docker-stubs.sh --clean

# 2. The real sources. COPY keeps the files' modification times, which may be
#    older than the stub build's outputs: touch the crate roots so cargo
#    rebuilds the reachguard crate rather than reusing the stub.
COPY . .
RUN touch src/lib.rs src/main.rs \
    && cargo build --release --locked --bin reachguard

# ---------------------------------------------------------------------------
# Runtime stage
# ---------------------------------------------------------------------------
FROM debian:bookworm-slim

# ca-certificates: TLS to anything outside; curl: the HEALTHCHECK below.
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates curl \
    && rm -rf /var/lib/apt/lists/*

# Non-root user with a fixed uid (Kubernetes runAsNonRoot checks a numeric uid).
RUN groupadd --system --gid 10001 reachguard \
    && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/reachguard \
       --shell /usr/sbin/nologin reachguard \
    && mkdir -p /var/lib/reachguard/tables \
    && chown -R 10001:10001 /var/lib/reachguard

COPY --from=build /src/target/release/reachguard /usr/local/bin/reachguard
# Configuration (reachguard.toml, robots/, requests/) is read-only, owned by root.
COPY --from=build /src/config /etc/reachguard

ENV REACHGUARD_SERVER_LISTEN=0.0.0.0:50051 \
    REACHGUARD_TABLE_PATH=/var/lib/reachguard/tables/puma560-default.rgcells

USER 10001:10001
WORKDIR /var/lib/reachguard

# Build the cell table now, as the runtime user, so that a container is ready
# in seconds and can run with a read-only root filesystem. (The service also
# builds it at first start when the file is missing, e.g. for another grid.)
RUN reachguard precompute --grid default \
    --out /var/lib/reachguard/tables/puma560-default.rgcells

EXPOSE 50051

HEALTHCHECK --interval=10s --timeout=3s --start-period=60s --retries=3 \
    CMD curl -fsS http://127.0.0.1:50051/healthz || exit 1

ENTRYPOINT ["/usr/local/bin/reachguard"]
CMD ["serve", "--config", "/etc/reachguard/reachguard.toml"]
