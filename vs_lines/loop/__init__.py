"""The runner: one loop for every plant and law, its stop rules from the measured floor, the stated
accuracy, the summary."""
