"""The planner's tree in the page while it grows, and once the run has ended.

Both the session's plan (`app`) and the recording (`recording`) stream a planner's progress
into a `SceneView` and then complete the drawing from the returned tree; this is that one
piece of logic, so the two cannot drift apart.
"""

from __future__ import annotations

from workbench.planners import Progress, Tree
from workbench.server.scene_view import SceneView

# Planners whose tree is rewired while it grows: the streamed edges are stale at the end.
REWIRING = ("rrt-star", "rrt-star-connect", "informed-rrt-star")


def stream(view: SceneView, p: Progress, *, force: bool = False) -> bool:
    """Queue a progress snapshot's new nodes at their own indices (see
    `SceneView.add_tree_nodes`: a later X_end try's indices follow the earlier tries' counts,
    not what was reported). True when the view sent an update."""
    return view.add_tree_nodes(
        p.new_nodes,
        p.new_parents,
        p.new_tree_ids,
        p.new_collided,
        first_index=int(p.tree_nodes) - len(p.new_nodes),
        force=force,
    )


def finish(view: SceneView, tree: Tree | None, *, planner: str, tries: int = 1) -> None:
    """Show the returned tree whole: the nodes not yet streamed are added, or, when the
    streamed drawing cannot be extended (a rewiring planner, or several X_end tries of which
    `tree` is the last one's), the tree is drawn afresh."""
    if tree is None:
        return
    drawn = view.reported_nodes
    if planner in REWIRING or tries > 1 or drawn > len(tree.nodes):
        view.draw_tree(tree.nodes, tree.parents, tree.tree_ids, tree.collided)
        return
    sent_collided = view.tree.collided_count if view.tree is not None else 0
    view.add_tree_nodes(
        tree.nodes[drawn:],
        tree.parents[drawn:],
        tree.tree_ids[drawn:],
        tree.collided[sent_collided:],
        first_index=drawn,
        force=True,
    )
