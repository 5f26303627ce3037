"""The technique tree of a dataset: folders, groups, their recordings, the files that broke and
the folders not scanned (a link back to a folder already scanned, a folder that cannot be listed).

Every name and path is valid Unicode (``errors.printable``): a file name that is not UTF-8 is
shown with its bytes as ``\\xNN``, which any label can take.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.dataset import Dataset
from ..core.errors import printable


@dataclass
class TreeNode:
    """One row of the technique tree."""

    kind: str  # "dataset" | "folder" | "group" | "recording" | "broken" | "skipped" (a folder not scanned)
    name: str
    path: str  # dataset-relative: folder or group path, or file path for recordings
    children: list[TreeNode] = field(default_factory=list)
    frames: int | None = None  # recordings: frame count
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    group: str | None = None  # the group path this row belongs to (recordings and groups)

    def walk(self):
        yield self
        for child in self.children:
            yield from child.walk()

    @property
    def recording_count(self) -> int:
        return sum(1 for n in self.walk() if n.kind == "recording")

    @property
    def broken_count(self) -> int:
        return sum(1 for n in self.walk() if n.kind == "broken")

    @property
    def group_count(self) -> int:
        return sum(1 for n in self.walk() if n.kind == "group")


def build_tree(dataset: Dataset) -> TreeNode:
    """Dataset → folders → technique groups → recordings; unreadable files stay in as "broken"."""
    root = TreeNode(kind="dataset", name=printable(dataset.root.name or str(dataset.root)), path=".")
    folders: dict[str, TreeNode] = {".": root}
    group_nodes: dict[str, TreeNode] = {}
    for group in dataset.groups:
        parts = [] if group.path == "." else group.path.split("/")
        parent = root
        for depth in range(len(parts) - 1):
            folder_path = "/".join(parts[: depth + 1])
            if folder_path not in folders:
                node = TreeNode(kind="folder", name=parts[depth], path=folder_path)
                parent.children.append(node)
                folders[folder_path] = node
            parent = folders[folder_path]
        group_node = TreeNode(
            kind="group",
            name=group.name,
            path=group.path,
            group=group.path,
            warnings=list(group.warnings),
            errors=[e.describe() for e in group.errors],
        )
        parent.children.append(group_node)
        group_nodes[group.path] = group_node
        errors_by_file = {}
        for error in group.errors:
            errors_by_file.setdefault(error.file, []).append(error.describe())
        readable = {group.relative(r.source): r for r in group.recordings if r.source is not None}
        for file in group.files:
            rel = group.relative(file)
            if rel in readable:
                recording = readable[rel]
                node = TreeNode(
                    kind="recording",
                    name=printable(file.name),
                    path=rel,
                    frames=recording.frames,
                    warnings=list(recording.warnings) + [w for w in group.warnings if w.startswith(rel + " ")],
                    group=group.path,
                )
            else:
                node = TreeNode(
                    kind="broken",
                    name=printable(file.name),
                    path=rel,
                    errors=errors_by_file.get(rel, ["could not be read"]),
                    group=group.path,
                )
            group_node.children.append(node)
    for skipped in dataset.skipped:
        above, _, name = skipped.file.rpartition("/")
        parent = group_nodes.get(above) or folders.get(above or ".", root)
        parent.children.append(TreeNode(kind="skipped", name=name, path=skipped.file, errors=[skipped.describe()]))
    return root
