"""Campaigns, the paper's experiments, executors and the result store."""
