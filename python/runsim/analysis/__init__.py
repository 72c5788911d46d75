"""Analysis of logs: divergence, convergence, steps and the robot's figures of merit (docs/metrics.md)."""
