"""What every agent shares: the environment, the metrics, the Agent protocol with its episode callback
and ``TrainingStopped``, seeding, and the run-directory format (one writer, one reader)."""
