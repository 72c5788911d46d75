"""Figures drawn from saved logs only (matplotlib, Agg backend)."""
