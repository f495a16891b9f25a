"""What the ROS test nodes share: /tf messages as plain records, and a wait
with a deadline."""

import time


def transform_records(message):
    """``[(stamp ns, parent, child, (x, y, z), (qx, qy, qz, qw))]`` of a TFMessage."""
    records = []
    for t in message.transforms:
        tr, r = t.transform.translation, t.transform.rotation
        records.append((t.header.stamp.to_nsec(), t.header.frame_id, t.child_frame_id,
                        (tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w)))
    return records


def wait_for(condition, what, deadline, step=0.01):
    """Poll ``condition`` until it holds; AssertionError after ``deadline`` s."""
    end = time.monotonic() + deadline
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {deadline:g} s waiting for {what}")
        time.sleep(step)
