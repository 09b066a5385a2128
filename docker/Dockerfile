# syntax=docker/dockerfile:1
# granmixd, the granmix HTTP/JSON service, in a container.
#
#   docker build -f docker/Dockerfile -t granmix .      (from the repository root)
#   docker run --rm -p 127.0.0.1:8080:8080 granmix
#   curl -s localhost:8080/v1/example | curl -s -H 'Content-Type: application/json' -d @- localhost:8080/v1/msd
#
# Or with buildah, as tests/scripts/test_docker.sh does:
#   buildah bud --isolation chroot -f docker/Dockerfile -t granmix .
#
# The build stage runs the project's own targets (make deps-build: the
# compiler and the -dev packages only, no test tools; make; make install)
# and lists the Debian packages that hold the shared libraries granmixd
# and granmix link, found with ldd (the files' real paths, as dpkg knows
# them; GSL is linked statically, so it is not among them).  The runtime stage installs exactly those, adds the two
# programs and a health check that needs no HTTP client, and runs as an
# unprivileged user.  Configuration is by GRANMIXD_* variables only
# (granmixd --help): the command line sets nothing, so every variable,
# compose's included, is honoured.

# ---- build ------------------------------------------------------------------
FROM debian:bookworm-slim AS build
# make itself, to run the project's targets; `make deps-build` installs the
# rest.  The Makefile alone first: this layer is reused until it changes.
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends make \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY Makefile ./
RUN make deps-build && rm -rf /var/lib/apt/lists/*
COPY . .
RUN make -j"$(nproc)" all \
    && make install PREFIX=/usr/local DESTDIR=/out \
    && ldd /out/usr/local/bin/granmixd /out/usr/local/bin/granmix \
       | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | xargs -r realpath | sort -u \
       | xargs -r dpkg -S | cut -d: -f1 | sort -u \
       | grep -vx 'libc6' > /out/runtime-packages \
    && echo "runtime packages: $(tr '\n' ' ' < /out/runtime-packages)"

# ---- runtime ------------------------------------------------------------------
FROM debian:bookworm-slim
COPY --from=build /out/runtime-packages /usr/local/share/granmix/runtime-packages
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
       $(cat /usr/local/share/granmix/runtime-packages) \
    && rm -rf /var/lib/apt/lists/* /var/cache/apt/* /var/log/apt /var/log/dpkg.log \
    && useradd --system --uid 10001 --user-group --no-create-home \
       --home-dir /nonexistent --shell /usr/sbin/nologin granmix
COPY --from=build /out/usr/local/bin/granmixd /out/usr/local/bin/granmix /usr/local/bin/
COPY docker/healthcheck.sh /usr/local/bin/granmixd-healthcheck
USER granmix:granmix
# Every interface inside the container (publish the port deliberately);
# any GRANMIXD_* variable given at run time wins over these.
ENV GRANMIXD_BIND=0.0.0.0 \
    GRANMIXD_PORT=8080
EXPOSE 8080
# granmixd finishes the requests in flight on SIGTERM (up to
# GRANMIXD_SHUTDOWN_SECONDS, 30 by default): give `docker stop -t` more.
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/granmixd-healthcheck"]
CMD ["/usr/local/bin/granmixd"]
