"""Storage: the database, its tables and migrations, the document store and the gallery query.

Knows SQLAlchemy and Alembic, not HTTP: its errors (:mod:`service.storage.errors`)
are plain exceptions that the API maps to problems.
"""
