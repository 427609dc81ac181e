"""Jobs: long work queued, run in the background and reported (docs/design.md §8.7)."""
