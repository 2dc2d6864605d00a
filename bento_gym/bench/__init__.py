"""Benchmarks behind ``bento-gym bench``: one module per measurement, timing in :mod:`.timing`.

Each measurement module exposes ``run(quick: bool = False) -> dict`` (JSON-serialisable) and
``report(result: dict) -> str`` (a human-readable table).
"""
