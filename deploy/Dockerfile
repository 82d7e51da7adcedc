# smpc serve in a container. Multi-stage: the builder compiles HiGHS from source (cmake,
# libclang for highs-sys's bindgen) and the release binary; the runtime image holds the
# binary alone. Build from the repository's root:
#   docker build -f deploy/Dockerfile -t smpc .
#   docker run -p 8080:8080 -v $PWD/keys:/etc/smpc:ro smpc
FROM rust:1-bookworm AS builder
RUN apt-get update -qq \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq cmake libclang-dev make g++ \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin smpc

FROM debian:bookworm-slim
RUN useradd --system --no-create-home smpc
COPY --from=builder /src/target/release/smpc /usr/local/bin/smpc
USER smpc
EXPOSE 8080
# keys: one a line; every /v1 request then needs "Authorization: Bearer KEY"
ENTRYPOINT ["/usr/local/bin/smpc", "serve", "--addr", "0.0.0.0:8080", "--api-key-file", "/etc/smpc/api-keys"]
