"""assist_common: the bottom floor of the workspace.

Scenario parameters (typed schema and the YAML defaults of every task and
scenario), metric keys, QoS profiles, message conversions and checks, and the
node kit every node is built from. Imports no other workspace package.
"""
