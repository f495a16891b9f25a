"""Writing what the render saw: ``save_image`` (PNG), ``write_gif`` (one
palette, looping) and ``write_mp4`` (H.264 through ffmpeg). Every file is
written through ``description.files.atomic_output``: a reader sees the old
file or the new one, and a failed or stopped write leaves nothing behind."""

import contextlib
import os
import subprocess

from ..description.files import atomic_output
from ..system.processes import die_with_parent, log_tail
from .errors import RenderError

ENCODE_TIMEOUT = 300.0            # s for ffmpeg to finish once it has every frame


def save_image(image, path):
    with atomic_output(path, suffix=".png") as temporary:
        image.save(temporary, format="PNG", optimize=True)


def write_gif(frames, path, fps):
    """An animated GIF, one palette for every frame, played in a loop."""
    from PIL import Image
    # The palette comes from up to six frames spread over the motion.
    samples = frames[:: max(1, len(frames) // 6)][:6]
    width, height = frames[0].size
    sheet = Image.new("RGB", (width, height * len(samples)))
    for index, frame in enumerate(samples):
        sheet.paste(frame, (0, height * index))
    palette = sheet.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    indexed = [frame.quantize(palette=palette, dither=Image.Dither.NONE)
               for frame in frames]
    with atomic_output(path, suffix=".gif") as temporary:
        indexed[0].save(temporary, format="GIF", save_all=True,
                        append_images=indexed[1:], duration=round(1000.0 / fps),
                        loop=0, optimize=False, disposal=1)


def write_mp4(frames, path, fps):
    """An H.264 MP4 (yuv420p, plays in browsers) made by ffmpeg."""
    # ffmpeg picks the container from the name: the temporary file ends in .mp4.
    with atomic_output(path, suffix=".mp4") as temporary:
        log_path = temporary + ".log"
        try:
            _encode(frames, temporary, fps, log_path)
        finally:
            with contextlib.suppress(OSError):
                os.unlink(log_path)


def _encode(frames, output, fps, log_path):
    width, height = frames[0].size
    argv = ["ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
            "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", f"{fps:g}", "-i", "-",
            "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
            output]
    with open(log_path, "ab") as log:
        try:
            encoder = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=log,
                                       stderr=subprocess.STDOUT, start_new_session=True,
                                       preexec_fn=die_with_parent)
        except OSError as error:
            raise RenderError(f"cannot start ffmpeg: {error.strerror}") from None
        try:
            for frame in frames:
                encoder.stdin.write(frame.tobytes())
            encoder.stdin.close()
            status = encoder.wait(timeout=ENCODE_TIMEOUT)
        except BrokenPipeError:           # ffmpeg gave up and closed its input
            _end(encoder)
            raise RenderError(f"ffmpeg stopped early: {log_tail(log_path, 3)}") from None
        except subprocess.TimeoutExpired:
            _end(encoder)
            raise RenderError(f"ffmpeg did not finish within {ENCODE_TIMEOUT:g} s") from None
        except BaseException:
            _end(encoder)
            raise
    if status != 0:
        raise RenderError(f"ffmpeg failed (exit {status}): {log_tail(log_path, 3)}")


def _end(encoder):
    encoder.kill()
    with contextlib.suppress(OSError):
        encoder.stdin.close()
    encoder.wait()
