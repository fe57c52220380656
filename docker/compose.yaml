# Run from the repository root:  docker compose -f docker/compose.yaml up --build
services:
  celtic:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: celtic-canvas:latest
    ports:
      - "8000:8000"
    environment:
      CELTIC_DATA_DIR: /data
      # PostgreSQL instead of the embedded SQLite (uncomment the db service below too;
      # the image then needs the driver: add "psycopg[binary]" to the dependencies).
      # CELTIC_DATABASE_URL: postgresql+psycopg://celtic:celtic@db:5432/celtic
    volumes:
      - celtic-data:/data
    restart: unless-stopped
    # depends_on:
    #   db:
    #     condition: service_healthy

  # db:
  #   image: postgres:16
  #   environment:
  #     POSTGRES_USER: celtic
  #     POSTGRES_PASSWORD: celtic
  #     POSTGRES_DB: celtic
  #   volumes:
  #     - pg-data:/var/lib/postgresql/data
  #   healthcheck:
  #     test: ["CMD-SHELL", "pg_isready -U celtic -d celtic"]
  #     interval: 5s
  #     retries: 10
  #   restart: unless-stopped

volumes:
  celtic-data:
  # pg-data:
