# The TrustScout app image: stateless; all state lives in the database named by DATABASE_URL.
FROM python:3.11-slim
WORKDIR /app
COPY pyproject.toml README.md alembic.ini ./
COPY backend ./backend
COPY frontend ./frontend
COPY migrations ./migrations
COPY experiment_configs ./experiment_configs
# Editable, so the code finds migrations/, frontend/ and alembic.ini beside it (PROJECT_ROOT).
RUN pip install --no-cache-dir -e .
ENV TRUSTSCOUT_ENV=production
EXPOSE 8000
CMD ["sh", "-c", "trustscout db upgrade && trustscout serve --host 0.0.0.0 --port 8000"]
