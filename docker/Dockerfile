# syntax=docker/dockerfile:1
# meshprep container: the service (`meshprep serve`, the default command) or any other
# subcommand (`docker run IMAGE batch ...`). Build from the repository root:
#   docker build -f docker/Dockerfile -t meshprep .
# With podman (buildah) add --format docker: its default OCI format has no HEALTHCHECK and drops
# it with a warning. docker/test.sh builds it that way from a debootstrapped base and checks it:
#   podman build --format docker --build-arg DEBIAN_IMAGE=localhost/debian:bookworm -f docker/Dockerfile -t meshprep .
# Two stages: the build stage installs exactly scripts/setup.sh's dependency list and builds;
# the runtime stage gets only the shared libraries the binary links (found with ldd + dpkg -S in
# the build stage, so the list cannot drift from the build), runs as a non-root user, and checks
# /healthz.

ARG DEBIAN_IMAGE=debian:bookworm-slim

FROM ${DEBIAN_IMAGE} AS build
WORKDIR /src
COPY scripts/setup.sh scripts/setup.sh
RUN bash scripts/setup.sh && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMESHPREP_TESTS=OFF \
 && cmake --build /build --target meshprep \
 && install -D -m 0755 /build/service/meshprep /out/usr/local/bin/meshprep \
 && /build/service/meshprep --version
# The runtime packages: the Debian package of every shared library the binary loads.
# (dpkg knows some of them under /lib only: usrmerge moved the files, not the database.)
# Plus the one data package the binary reads: libjs-three, which the HTML report's 3D view inlines.
RUN { ldd /build/service/meshprep | awk '/=> \// {print $3}' | xargs -r realpath \
      | while read -r lib; do dpkg -S "$lib" 2>/dev/null || dpkg -S "${lib#/usr}"; done \
      | cut -d: -f1; echo libjs-three; } | sort -u > /out/runtime-packages.txt \
 && cat /out/runtime-packages.txt

FROM ${DEBIAN_IMAGE} AS runtime
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
# apt-get clean: a base without the official images' docker-clean apt hook (a debootstrapped one)
# would keep the downloaded .debs and apt's package caches in this layer (~90 MB).
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive xargs -a /tmp/runtime-packages.txt apt-get install -y -qq --no-install-recommends \
 && apt-get clean && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && groupadd --system --gid 10001 meshprep \
 && useradd --system --uid 10001 --gid meshprep --home-dir /data --shell /usr/sbin/nologin meshprep \
 && mkdir -p /data/input /data/state /data/batch \
 && chown -R meshprep:meshprep /data
COPY --from=build /out/usr/local/bin/meshprep /usr/local/bin/meshprep
COPY --from=build /src/examples/bracket.stl /src/examples/bracket_clean.json /usr/local/share/meshprep/examples/

USER 10001:10001
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080
# bash's /dev/tcp: no curl in the image. Healthy when /healthz answers 200.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\nHost: localhost\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200'"]
ENTRYPOINT ["/usr/local/bin/meshprep"]
CMD ["serve", "--port", "8080", "--bind", "0.0.0.0", "--data-root", "/data/input", "--state-dir", "/data/state", "--token-file", "/run/secrets/meshprep_token", "--workers", "2"]
