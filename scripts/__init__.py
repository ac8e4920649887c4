"""Command-line tools: demonstrations, dictionaries, rollouts and videos."""
