"""Participant keys: the secret part of a participant's session link.

A key is an HMAC of the participant id under the study database's own secret (``meta``
``web_secret``, made once), so links stay valid across server restarts and a participant
cannot make another participant's link.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import secrets
import sqlite3

from evakit.store.database import get_meta, set_meta, transaction

SECRET_KEY = "web_secret"


def session_secret(conn: sqlite3.Connection) -> str:
    """The database's session secret (made and stored on first use)."""
    secret = get_meta(conn, SECRET_KEY)
    if secret is None:
        with transaction(conn):
            secret = get_meta(conn, SECRET_KEY)
            if secret is None:
                secret = secrets.token_urlsafe(32)
                set_meta(conn, SECRET_KEY, secret)
    return secret


def participant_key(secret: str, participant: str, kind: str = "participant") -> str:
    """The key of ``participant``'s link (22 URL-safe characters).

    ``kind`` separates the links of perception-study raters (``rater``) from participants'.
    """
    mac = hmac.new(secret.encode(), f"{kind}:{participant}".encode(), hashlib.sha256)
    return base64.urlsafe_b64encode(mac.digest()[:16]).decode().rstrip("=")


def rater_key(secret: str, rater: str) -> str:
    """The key of a perception-study rater's link."""
    return participant_key(secret, rater, kind="rater")


def key_matches(secret: str, participant: str, key: str | None,
                kind: str = "participant") -> bool:
    """Whether ``key`` is ``participant``'s key (constant-time comparison)."""
    if not key:
        return False
    return hmac.compare_digest(participant_key(secret, participant, kind).encode(),
                               key.encode("utf-8", "replace"))
