"""Entry point of a checkout: ``python launch.py [overrides]`` (one configuration x ``seeds``
trials), ``python launch.py -m learner=a,b opponent.pr=x,y`` (the grid); the same as the
installed console script ``soccer-farm`` (:mod:`orchestration.app`). docs/reading.md §4, §5."""

from orchestration.app import main

if __name__ == "__main__":
    main()
