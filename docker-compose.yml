# TrustScout scaled out: PostgreSQL, N stateless app replicas, and nginx in front.
#
#   TRUSTSCOUT_SECRET=$(openssl rand -hex 32) docker compose up -d --build
#   APP_REPLICAS=6 docker compose up -d          # more replicas, same database
#
# Everything is configured by environment variables (see README, section "scaling").  The app
# keeps no participant state in memory or on disk: every replica, and every worker process
# inside a replica, can serve any request, so nginx may send each request anywhere.
services:
  db:
    image: postgres:16
    environment:
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-trustscout}
      POSTGRES_DB: trustscout
    command: ["postgres", "-c", "max_connections=${POSTGRES_MAX_CONNECTIONS:-200}"]
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U postgres"]
      interval: 5s
      retries: 10

  # Runs the Alembic migrations once, before any replica starts (replicas never race them).
  migrate:
    build: .
    command: ["trustscout", "db", "upgrade"]
    environment:
      DATABASE_URL: postgresql+psycopg://postgres:${POSTGRES_PASSWORD:-trustscout}@db:5432/trustscout
      TRUSTSCOUT_ENV: production
      TRUSTSCOUT_SECRET: ${TRUSTSCOUT_SECRET:?set TRUSTSCOUT_SECRET to a long random string}
    depends_on:
      db:
        condition: service_healthy
    restart: "no"

  app:
    build: .
    command:
      - sh
      - -c
      - exec trustscout serve --host 0.0.0.0 --port 8000 --workers "$${APP_WORKERS:-2}"
    environment:
      DATABASE_URL: postgresql+psycopg://postgres:${POSTGRES_PASSWORD:-trustscout}@db:5432/trustscout
      TRUSTSCOUT_ENV: production
      TRUSTSCOUT_SECRET: ${TRUSTSCOUT_SECRET:?set TRUSTSCOUT_SECRET to a long random string}
      APP_WORKERS: ${APP_WORKERS:-2}
      FORWARDED_ALLOW_IPS: "*"  # uvicorn trusts nginx's X-Forwarded-* headers
    expose:
      - "8000"  # reached through the proxy only; no host port, so replicas never clash
    deploy:
      replicas: ${APP_REPLICAS:-3}
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/v1/health', timeout=2)"]
      interval: 10s
      retries: 3
    depends_on:
      migrate:
        condition: service_completed_successfully
    restart: unless-stopped

  proxy:
    image: nginx:1.28-alpine
    volumes:
      - ./deploy/nginx.conf:/etc/nginx/nginx.conf:ro
    ports:
      - "${HTTP_PORT:-8000}:80"
    depends_on:
      - app
    restart: unless-stopped

volumes:
  pgdata:
