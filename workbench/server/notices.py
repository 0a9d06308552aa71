"""viser's own browser notices: the "Software WebGL rendering detected" toast.

viser's client shows that toast on every page load when WebGL runs on the CPU (SwiftShader,
llvmpipe) and never closes it, so it covers the corner of the panel for good. The workbench says
it once: the first tab of a server sees it for `FIRST_S`, later tabs only briefly (the toast is
shown on mount, so the removal has to come after it). The toast's id is viser's
(`client/src/BrowserWarning.tsx`); removing it goes through viser's RemoveNotificationMessage.
"""

from __future__ import annotations

import logging
import threading

log = logging.getLogger(__name__)

SOFTWARE_WEBGL_ID = "webgl-software-rendering"
FIRST_S = 8.0  # the first tab: time to read it
LATER_S = 1.5  # later tabs: just after the page has mounted

_said = threading.Event()


def hide_software_webgl_notice(client, delay_s: float | None = None) -> threading.Timer:
    """Remove the software-WebGL toast from `client`'s page after delay_s (default: FIRST_S
    for the server's first tab, LATER_S after). Returns the started timer."""
    if delay_s is None:
        delay_s = LATER_S if _said.is_set() else FIRST_S
        _said.set()

    def hide() -> None:
        try:
            from viser._messages import RemoveNotificationMessage

            client._websock_connection.queue_message(RemoveNotificationMessage(SOFTWARE_WEBGL_ID))
        except Exception as exc:  # a viser without this message: the toast just stays
            log.debug("could not hide the software WebGL notice: %s", exc)

    timer = threading.Timer(delay_s, hide)
    timer.daemon = True
    timer.start()
    return timer
