"""assist_bags: rosbag2-format MCAP recording and replay (recorder and player nodes,
``assist bag``). Depends only on assist_common."""
