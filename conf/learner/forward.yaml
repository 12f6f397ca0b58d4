# A scripted team (not in the paper): forward. With opponent.pr=0 it measures a simulator fact (docs/reading.md §1.12).
name: forward
