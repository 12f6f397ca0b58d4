# @package _global_
# The project's default reading of the paper (docs/reading.md): nothing changed.
reading: default
