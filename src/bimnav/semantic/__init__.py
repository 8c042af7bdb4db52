"""Room-level semantic map: directed B-hypergraph of spaces and doors, and its planner."""

from bimnav.semantic.hypergraph import Hyperedge, Hypergraph
from bimnav.semantic.passage_table import Passage
from bimnav.semantic.planner import RoomPlanner, SiteConditions
from bimnav.semantic.route import RoomRoute, StoreyChange, Waypoint
from bimnav.semantic.sbt import b_tree_edges, shortest_b_tree
from bimnav.semantic.semantic_map import SemanticMap, build_semantic_map
from bimnav.semantic.weights import DEFAULT_PROFILE, TERMS, WeightProfile

__all__ = [
    "DEFAULT_PROFILE",
    "TERMS",
    "Hyperedge",
    "Hypergraph",
    "Passage",
    "RoomPlanner",
    "RoomRoute",
    "StoreyChange",
    "SemanticMap",
    "SiteConditions",
    "Waypoint",
    "WeightProfile",
    "b_tree_edges",
    "build_semantic_map",
    "shortest_b_tree",
]
