"""The statuses a summary reports besides the servo loop's (:class:`vs_lines.loop.loop.Status`): how a replay
and a weld's seams end. Declared here once, below every room that reports them; :class:`vs_lines.api.Status` is
the one type of them all."""

from __future__ import annotations

#: A replay (`vs-lines track`) followed the part in at least one frame; a replay that followed it in none ends
#: ``lost_features``, as a servo run that lost it does.
TRACKED = "tracked"
#: A seam welded from end to end (`vs-lines weld`).
WELDED = "welded"
#: A seam not welded: an earlier seam or the reach did not succeed, or the weld was interrupted.
NOT_WELDED = "not_welded"
