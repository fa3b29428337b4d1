"""The fault suite: each fault of issue 25 run as a user would meet it, in a subprocess with a time limit."""
