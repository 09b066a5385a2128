# granmixd with Docker Compose, from the repository root:
#   docker compose -f docker/compose.yaml up --build
#   curl -s localhost:8080/v1/example | curl -s -H 'Content-Type: application/json' -d @- localhost:8080/v1/msd
services:
  granmixd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: granmix:latest
    ports:
      - "127.0.0.1:8080:8080"   # loopback only; widen deliberately
    environment:
      # sysconf sees the host's cores, not the container's CPU limit: say it.
      GRANMIXD_THREADS: "2"
      GRANMIXD_WORKERS: "2"
      GRANMIXD_MAX_CONNECTIONS: "512"
      GRANMIXD_PER_IP_CONNECTIONS: "128"
      GRANMIXD_MAX_INFLIGHT: "64"
      GRANMIXD_TIMEOUT: "15"
      GRANMIXD_MAX_BODY: "4M"
      GRANMIXD_COMPUTE_SECONDS: "10"
      GRANMIXD_SHUTDOWN_SECONDS: "30"
      # GRANMIXD_CORS_ORIGINS: "https://app.example"
    read_only: true
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    stop_signal: SIGTERM
    stop_grace_period: 40s      # more than GRANMIXD_SHUTDOWN_SECONDS
    restart: unless-stopped
    deploy:
      resources:
        limits:
          cpus: "2"
          memory: 1g
