"""Application handlers: sessions follow file loads, saves and undo."""

import bpy
from bpy.app.handlers import persistent

from . import bridge


@persistent
def _load_pre(*_args):
    bridge.close_all()


@persistent
def _save_pre(*_args):
    # A save (and the autosave that shares this path) stores every idle session.
    for obj in bpy.data.objects:
        if bridge.is_growth(obj) and obj.velogrow.uid in bridge._sessions:
            sess = bridge._sessions[obj.velogrow.uid]
            if not sess.busy:
                try:
                    bridge.save_state(obj, sess)
                except Exception as exc:  # never block a save
                    print(f"velogrow: could not store {obj.name}: {exc}")


@persistent
def _undo_post(*_args):
    bridge.drop_stale_sessions()


_HANDLERS = (("load_pre", _load_pre), ("save_pre", _save_pre), ("undo_post", _undo_post),
             ("redo_post", _undo_post))


def register():
    for name, fn in _HANDLERS:
        getattr(bpy.app.handlers, name).append(fn)


def unregister():
    for name, fn in _HANDLERS:
        lst = getattr(bpy.app.handlers, name)
        if fn in lst:
            lst.remove(fn)
    bridge.close_all()
