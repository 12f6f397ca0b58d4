"""Entry point of :func:`benchmarks.measure.run_in_subprocess`.

``python -m benchmarks._child package.module:function '{"kwarg": ...}'`` calls the function
and prints its dict as JSON on a line starting with ``RESULT_MARK``. Only the standard library
is imported before the call, so the function can time the project's imports itself.
"""

import importlib
import json
import sys

from benchmarks.measure import RESULT_MARK


def main(argv: list[str]) -> int:
    target, kwargs = argv[0], json.loads(argv[1]) if len(argv) > 1 else {}
    module, _, func = target.partition(":")
    result = getattr(importlib.import_module(module), func)(**kwargs)
    sys.stdout.write(RESULT_MARK + json.dumps(result) + "\n")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
