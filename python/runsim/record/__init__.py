"""Run folders, per-tick logs (log.npz, docs/log_format.md), results files and video."""
