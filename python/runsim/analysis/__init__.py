"""Analysis of logs and states: divergence, convergence, steps, falls and the robot's figures of
merit (docs/metrics.md). For one's own loops: :class:`runsim.analysis.metrics.DivergenceDetector`
(point-mass / planner runs) and :class:`runsim.analysis.falls.FallDetector` (MuJoCo states)."""
