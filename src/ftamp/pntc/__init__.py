"""PNTC: the planning domain, Π (the table of rules that turns a state sequence into a factored
NLP), the graphs it builds with every factor bound to its provenance, and their relaxations."""

from ftamp.pntc.builder import build_graph, build_partial_graph
from ftamp.pntc.domain import Domain
from ftamp.pntc.facts import Facts
from ftamp.pntc.graph import PNTCGraph
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.provenance import Binding, Provenance, Trace
from ftamp.pntc.rules import RULES, RULES_BY_NAME, Rule

__all__ = ["Binding", "BuildOptions", "Domain", "Facts", "PNTCGraph", "Provenance", "RULES",
           "RULES_BY_NAME", "Rule", "Trace", "build_graph", "build_partial_graph"]
