# syntax=docker/dockerfile:1
# locomem container images (multi-stage).
#   docker build -f deploy/Dockerfile --target memory     -t locomem-memory:0.1.0 .
#   docker build -f deploy/Dockerfile --target prediction -t locomem-prediction:0.1.0 .
# The build stage installs dependencies with the same script CI runs
# (.ci/run -> scripts/test.sh -> deploy/install-deps.sh); the runtime stages
# install only `deploy/install-deps.sh --runtime` (the .deb's Depends too).

FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN ./deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_INSTALL_PREFIX=/usr \
      -DLOCOMEM_BUILD_TESTS=OFF -DLOCOMEM_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" \
 && DESTDIR=/out cmake --install /build --strip

FROM debian:bookworm-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh
# Fixed ids so Kubernetes runAsUser/fsGroup and volume ownership line up.
RUN groupadd --system --gid 10001 locomem \
 && useradd --system --uid 10001 --gid locomem --home-dir /var/lib/locomem --shell /usr/sbin/nologin locomem \
 && install -d -o locomem -g locomem -m 0750 /var/lib/locomem
COPY --from=build /out/ /
USER 10001:10001
WORKDIR /var/lib/locomem
VOLUME ["/var/lib/locomem"]

FROM runtime AS memory
EXPOSE 50051
HEALTHCHECK --interval=10s --timeout=5s --start-period=20s --retries=3 \
  CMD ["/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
ENTRYPOINT ["/usr/bin/locomem-memory"]
CMD ["--config", "/etc/locomem/memory.yaml", "--listen", "0.0.0.0:50051", "--db", "/var/lib/locomem/memory.db"]

FROM runtime AS prediction
EXPOSE 50051 8080
HEALTHCHECK --interval=10s --timeout=5s --start-period=20s --retries=3 \
  CMD ["/usr/bin/locomem-probe", "--addr", "127.0.0.1:50051", "--timeout", "3"]
ENTRYPOINT ["/usr/bin/locomem-prediction"]
CMD ["--config", "/etc/locomem/prediction.yaml", "--listen", "0.0.0.0:50051", "--http-listen", "0.0.0.0:8080", \
     "--db", "/var/lib/locomem/prediction.db"]
