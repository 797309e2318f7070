"""``assist view``: the running graph, live, in the Foxglove app, from a pip-only install.

A Foxglove WebSocket server (``foxglove-sdk``) in a process that joins the caller's
``ROS_DOMAIN_ID``. What it serves and how:

- every topic of the graph that has a publisher (looked for every
  :data:`~assist_bringup.live_view.server.DISCOVERY_PERIOD_S`; ``--topics`` narrows it),
  one Foxglove channel per topic, schema encoding ``ros2msg`` with the schema text the
  bag writer stores (:func:`assist_bags.bag.msgdefs.message_definition`), message
  encoding ``cdr``: the graph's own bytes go to the app, nothing is decoded;
- lazily: a topic gets a ROS reader only while some client is subscribed to its channel
  (no client, no reader, so no publisher of the graph sends the view anything);
- throttled per channel: a reader keeps only the newest sample (keep-last 1); a loop at
  ``--throttle-hz`` H takes it and forwards it, so a channel carries
  min(topic rate, H) messages per second, always the newest, and the view's work grows
  with H × subscribed channels, not with the topics' rates (a 500 Hz ``/joint_states``
  costs it H takes per second).

Modules: :mod:`.channel_book` (which topics are served and read; no ROS, no Foxglove),
:mod:`.recipe` (the URL and how to open it; the repository's layout file
``docs/foxglove/assist_layout.json``), :mod:`.server` (the process: rclpy node + Foxglove server),
:mod:`.child` (``assist run --view``: the server as a child process for the run).
"""
