# Multi-stage build of the reachguard binary; the runtime image runs as a
# non-root user. (The service, health check and cell table arrive with the
# service issue; for now the image runs the debugging commands.)
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin reachguard

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home /var/lib/reachguard --create-home reachguard
COPY --from=build /src/target/release/reachguard /usr/local/bin/reachguard
COPY --from=build /src/config /etc/reachguard
USER reachguard
WORKDIR /var/lib/reachguard
ENTRYPOINT ["/usr/local/bin/reachguard"]
CMD ["dynamics", "--q", "0,0.78,-3.14,0,0.78,0"]
