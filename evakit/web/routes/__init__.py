"""Routes of the live server, one module per feature (each has ``routes(...) -> list``)."""
