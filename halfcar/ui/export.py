"""CSV export of result columns (full resolution, the CLI's column names and format)."""

from __future__ import annotations

from ..tables import to_csv as columns_to_csv

__all__ = ["columns_to_csv"]
