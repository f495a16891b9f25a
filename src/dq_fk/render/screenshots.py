"""Comparing screenshots: ``same_picture``, ``robot_visible`` (is the arm
drawn?), ``share_of_colour`` (how much of a picture is, say, RViz's
background) and ``trim_still`` (still frames cut from a video's ends)."""

import numpy as np


def same_picture(a, b):
    """True when two images of one size have every pixel equal."""
    from PIL import ImageChops
    return ImageChops.difference(a, b).getbbox() is None


def robot_visible(image, minimum_share=0.002):
    """True when enough strongly coloured pixels (the arm's links) show."""
    pixels = np.asarray(image).astype(np.int16)
    spread = pixels.max(axis=-1) - pixels.min(axis=-1)
    return float(np.mean(spread > 80)) >= minimum_share


def share_of_colour(image, colour):
    """The fraction of the pixels that are exactly ``colour`` (r, g, b)."""
    pixels = np.asarray(image)
    return float(np.mean(np.all(pixels == np.array(colour, np.uint8), axis=-1)))


def trim_still(frames, keep):
    """Drop still frames at both ends beyond ``keep`` of them."""
    def moving_from(sequence):
        for index in range(1, len(sequence)):
            if not same_picture(sequence[index - 1], sequence[index]):
                return index - 1
        return len(sequence) - 1
    if len(frames) < 3:
        return list(frames)
    start = max(0, moving_from(frames) - keep)
    end = len(frames) - max(0, moving_from(frames[::-1]) - keep)
    return list(frames[start:end]) if end - start >= 2 else list(frames)
