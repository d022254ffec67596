# Multi-stage image for atlasd and atlasctl. Not built by CI (no Docker engine runs there).
#   docker build -f docker/Dockerfile -t octoatlas .
#   docker run -p 50051:50051 -v atlas-data:/var/lib/octoatlas \
#     -v /path/to/etc:/etc/octoatlas:ro octoatlas
# Listening beyond loopback, atlasd starts only with auth: on, tokens and tls in its config, so
# mount a folder holding atlasd.yaml with those keys and the PEM files it names (README,
# "Security"); the example config baked in below makes the container refuse to start.
FROM debian:12 AS build
RUN apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      build-essential cmake pkg-config ca-certificates \
      liboctomap-dev libpcl-dev libeigen3-dev libboost-dev \
      libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler \
      libsqlite3-dev libgraphviz-dev libcli11-dev libspdlog-dev nlohmann-json3-dev \
      libyaml-cpp-dev zlib1g-dev libpng-dev libssl-dev libpq-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DATLAS_BUILD_TESTS=OFF \
    && cmake --build /build -j"$(nproc)" --target atlasd atlasctl

FROM debian:12-slim AS runtime
# Runtime libraries only (the -dev packages stay in the build stage).
RUN apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      liboctomap1.9 libgrpc++1.51 libprotobuf32 libsqlite3-0 libgvc6 libspdlog1.10 \
      libyaml-cpp0.7 zlib1g libpng16-16 libssl3 libpq5 \
      libpcl-common1.13 libpcl-features1.13 libpcl-filters1.13 libpcl-kdtree1.13 \
      libpcl-keypoints1.13 libpcl-registration1.13 libpcl-sample-consensus1.13 \
      libpcl-search1.13 libpcl-segmentation1.13 libgomp1 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --create-home --home-dir /var/lib/octoatlas octoatlas
COPY --from=build /build/server/atlasd /build/client/atlasctl /usr/local/bin/
COPY deploy/atlasd.example.yaml /etc/octoatlas/atlasd.yaml
USER octoatlas
WORKDIR /var/lib/octoatlas
EXPOSE 50051
# Inside a container the daemon must listen beyond loopback to be reachable.
ENTRYPOINT ["/usr/local/bin/atlasd", "--config", "/etc/octoatlas/atlasd.yaml", "--listen", "0.0.0.0:50051"]
