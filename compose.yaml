# halfcar beyond one box, on one Docker host: two app containers behind nginx, Redis as the
# shared result cache and the Celery broker, and a Celery worker for the background jobs and
# the fanned-out studies.  `docker compose up --build`, then http://127.0.0.1:8080
# (checked in CI with `docker compose config`; see docs/operations.md).
name: halfcar

x-halfcar: &halfcar
  build: .
  image: halfcar:latest
  environment:
    HALFCAR_REDIS_URL: redis://redis:6379/0
    WEB_CONCURRENCY: "2"
  depends_on:
    redis:
      condition: service_healthy
  restart: unless-stopped

services:
  redis:
    image: redis:7.4-alpine
    # Our own bound keeps the result cache under 512 MiB (LRU); maxmemory is the last line of
    # defence, and volatile-lru evicts only keys with an expiry (cache entries, job results),
    # never the Celery queues.
    command: ["redis-server", "--maxmemory", "1gb", "--maxmemory-policy", "volatile-lru",
              "--save", "", "--appendonly", "no"]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10
    restart: unless-stopped

  app1:
    <<: *halfcar

  app2:
    <<: *halfcar

  worker:
    <<: *halfcar
    command: ["celery", "-A", "app:celery_app", "worker", "--include", "halfcar.fanout",
              "--concurrency", "2", "--loglevel", "INFO"]
    healthcheck:
      test: ["CMD", "celery", "-A", "app:celery_app", "inspect", "ping", "--timeout", "5"]
      interval: 30s
      timeout: 10s
      retries: 3

  proxy:
    image: nginx:1.27-alpine
    ports:
      - "127.0.0.1:8080:80"
    configs:
      - source: nginx
        target: /etc/nginx/conf.d/default.conf
    depends_on:
      app1:
        condition: service_healthy
      app2:
        condition: service_healthy
    restart: unless-stopped

configs:
  nginx:
    content: |
      upstream halfcar {
        least_conn;
        server app1:8050 max_fails=2 fail_timeout=10s;
        server app2:8050 max_fails=2 fail_timeout=10s;
        keepalive 16;
      }
      server {
        listen 80;
        client_max_body_size 4m;
        location / {
          proxy_pass http://halfcar;
          proxy_http_version 1.1;
          proxy_set_header Connection "";
          proxy_set_header Host $$host;
          proxy_set_header X-Forwarded-For $$proxy_add_x_forwarded_for;
          proxy_read_timeout 90s;
          proxy_next_upstream error timeout http_502 http_503;
        }
      }
