"""Task graphs, scenario parameters, bag recording and replay, and the assist command."""
