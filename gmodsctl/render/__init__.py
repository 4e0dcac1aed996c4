"""Diagrams: the goal model in the thesis's notation (Figs. 4.2, 5.7, 5.26), the role model
(Figs. 4.3, 5.8) and instance trees, as Graphviz DOT or Mermaid text."""
