# The meshprep service with a data volume. From the repository root:
#   openssl rand -hex 32 > docker/token.txt                      # the bearer token (keep it private):
#   sudo chown 10001 docker/token.txt && chmod 600 docker/token.txt  # readable by the container's user only
#   docker compose -p meshprep -f docker/compose.yaml up -d --build
#   docker compose -p meshprep -f docker/compose.yaml ps                     # STATUS shows (healthy) once /healthz answers
# Put input meshes into the volume's input/ folder (the job API resolves job paths under it):
#   docker compose -p meshprep -f docker/compose.yaml cp bodies/. meshprep:/data/input/
services:
  meshprep:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: meshprep:latest
    command: ["serve", "--port", "8080", "--bind", "0.0.0.0", "--data-root", "/data/input", "--state-dir", "/data/state",
              "--token-file", "/run/secrets/meshprep_token", "--workers", "2"]
    ports:
      # Published on the host's loopback only: put a TLS reverse proxy in front for other hosts
      # (the bearer token travels in clear text over plain HTTP).
      - "127.0.0.1:8080:8080"
    volumes:
      - meshprep-data:/data
    secrets:
      - meshprep_token
    user: "10001:10001"
    read_only: true          # everything it writes goes to the /data volume or /tmp
    tmpfs:
      - /tmp
    security_opt:
      - no-new-privileges:true
    cap_drop: [ALL]
    restart: unless-stopped
    stop_grace_period: 60s   # SIGTERM first: running jobs are cancelled and requeued
    deploy:
      resources:
        limits:
          memory: 8g
    healthcheck:
      test: ["CMD", "bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200'"]
      interval: 30s
      timeout: 5s
      start_period: 10s
      retries: 3
volumes:
  meshprep-data:
secrets:
  meshprep_token:
    file: ./token.txt
