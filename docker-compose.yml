# PostgreSQL + the TrustScout app.  The scale-out section of the README extends this with
# several app replicas behind a reverse proxy.
services:
  db:
    image: postgres:16
    environment:
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-trustscout}
      POSTGRES_DB: trustscout
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U postgres"]
      interval: 5s
      retries: 10

  app:
    build: .
    environment:
      DATABASE_URL: postgresql+psycopg://postgres:${POSTGRES_PASSWORD:-trustscout}@db:5432/trustscout
      TRUSTSCOUT_SECRET: ${TRUSTSCOUT_SECRET:?set TRUSTSCOUT_SECRET to a long random string}
    depends_on:
      db:
        condition: service_healthy
    ports:
      - "8000:8000"

volumes:
  pgdata:
