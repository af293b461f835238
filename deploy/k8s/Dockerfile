# The biped CLI in a small image, for the Indexed Job in sweep-job.yaml.
#   docker build -f deploy/k8s/Dockerfile -t REGISTRY/biped:VERSION .
FROM rust:1.85-slim-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin biped

FROM debian:bookworm-slim
COPY --from=build /src/target/release/biped /usr/local/bin/biped
ENTRYPOINT ["/usr/local/bin/biped"]
