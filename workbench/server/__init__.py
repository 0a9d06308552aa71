"""The browser workbench (`workbench serve`): a thin viser view and controller over the API.

Tabs do not share state. Each browser tab (viser client) gets its own `Session` with its own
scene, panel options, last result, job runner and scene nodes (drawn through `client.scene` and
`client.gui`), so two students on one server can drag fruits and plan without disturbing each
other. `serve --scene FILE` only sets the scene every new tab starts from; a reloaded tab is a
new client and starts again from it. Only the recording (`Record`, `workbench record`) draws into
the server-wide scene, on a server of its own, since viser's serializer records that scope.

Files: Save scene, Export and Record write into the server's output directory
(`serve --out-dir`, default `./workbench-output`), named in the page, and also send each file to
the browser as a download.

Modules: `app` (server, sessions), `scene_view` (3-D drawing), `controls` (the panel), `jobs`
(one job per client, latest wins), `backend` (the door to the planning API), `servo_view`
(camera image, charts, Servo and Pick), `playback` (the timeline player), `recording` (.viser
replays), `tour` (the teaching demo), `live_tree` (the planner's tree while it grows),
`streaming` (progress line, Cancel, frames streamed while Servo and Pick run), `limits` (what
one tab may hold), `inputs` (panel values the page cannot offer), `origin` (only the
workbench's own page may open its websocket), `ports` (a busy port is an error).
"""

from workbench.server.app import Session, Workbench

__all__ = ["Session", "Workbench"]
