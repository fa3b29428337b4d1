"""The closed loop: scenarios, runs, stop conditions and summaries (wires the rooms below it)."""
