"""Application handlers: sessions follow file loads, saves, undo and deletions."""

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


_object_count = [-1]


@persistent
def _depsgraph_post(*_args):
    # A deleted growth object's session is closed (its worker and memory
    # freed). Cheap on every update: the objects are only looked through when
    # their number changed.
    n = len(bpy.data.objects)
    if n != _object_count[0]:
        _object_count[0] = n
        bridge.drop_orphan_sessions()


_HANDLERS = (("load_pre", _load_pre), ("save_pre", _save_pre),
             ("undo_post", _undo_post), ("redo_post", _undo_post),
             ("depsgraph_update_post", _depsgraph_post))


def register():
    for name, fn in _HANDLERS:
        getattr(bpy.app.handlers, name).append(fn)


def unregister():
    for name, fn in _HANDLERS:
        lst = getattr(bpy.app.handlers, name)
        if fn in lst:
            lst.remove(fn)
    bridge.close_all()
