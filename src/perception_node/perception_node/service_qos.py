"""The QoS of every service of the graph.

Each node serves a service one request at a time, and a request can take seconds
(segmenting a cloud, sampling an arrangement, stability checks).  rclpy's default service
QoS keeps 10 waiting requests: of 15 sent at once behind a long one, the oldest were dropped
by DDS and never answered (``tests/test_concurrent_calls.py``).  ``SERVICE_QUEUE`` keeps 32;
beyond that the oldest waiting request is still dropped, as with any keep-last queue.  It is
the one copy: every node of the graph imports it from here.
"""
from rclpy.qos import QoSProfile

#: Keep last 32 waiting requests, reliable, volatile: rclpy's service default but for the
#: depth (10).
SERVICE_QUEUE = QoSProfile(depth=32)
