"""The study database (SQLite) and the ingestion of answer files into it."""
