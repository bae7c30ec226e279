"""Benchmark scripts: each prints a table and writes JSON under build/bench/ (never a test)."""
