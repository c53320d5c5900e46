"""What the tree checks of tests/layout share: the C++ sources under the project's folders, and the
verdict (each finding printed, exit 1 if any, or if too few files were read to be the source tree)."""
import pathlib
import sys


def root_from_args() -> pathlib.Path:
    return pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2])


def sources(root: pathlib.Path, folders):
    """Every .h and .cpp below the given folders of `root`, sorted."""
    for folder in folders:
        for path in sorted((root / folder).rglob("*")):
            if path.suffix in (".h", ".cpp") and path.is_file():
                yield path


def verdict(root: pathlib.Path, files: int, findings, what: str) -> int:
    for f in findings:
        print(f)
    if files < 100:
        print(f"only {files} files under {root}: not the source tree?")
        return 1
    print(f"{files} files, {len(findings)} {what}")
    return 1 if findings else 0
