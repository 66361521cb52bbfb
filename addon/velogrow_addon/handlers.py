"""Application handlers: sessions follow file loads, saves, undo and deletions."""

import bpy
from bpy.app.handlers import persistent

from . import bridge, operators_growth, tick


@persistent
def _load_pre(*_args):
    # Loading a file ends the modal runs (their handlers go with the old file).
    operators_growth.end_all_runs()
    bridge.close_all()


@persistent
def _load_post(*_args):
    # A file saved during a run holds running = True; nothing runs after loading.
    clear_running_flags()
    fill_model_parameters()


def fill_model_parameters():
    """The Model Library's parameters of every scene's chosen model (a panel may not write
    them while it draws). Returns None: also a one-shot timer."""
    from . import properties
    for scene in bpy.data.scenes:
        properties.ensure_recipe_params(scene.velogrow)


@persistent
def _save_pre(*_args):
    # A save (and the autosave that shares this path) stores every session,
    # a running one once its batch in flight has landed (one batch: at most
    # the run's time budget per tick).
    try:
        bridge.separate_duplicates()
    except Exception as exc:  # never block a save
        print(f"velogrow: could not separate copied growth objects: {exc}")
    for obj in bpy.data.objects:
        if bridge.is_growth(obj) and obj.velogrow.uid in bridge._sessions:
            sess = bridge._sessions[obj.velogrow.uid]
            try:
                tick.settle(obj, sess)
            except Exception as exc:  # a failed batch: the growth before it is stored
                print(f"velogrow: {obj.name}: {exc}")
            try:
                bridge.save_state(obj, sess)
            except Exception as exc:  # never block a save
                print(f"velogrow: could not store {obj.name}: {exc}")


@persistent
def _undo_post(*_args):
    bridge.drop_stale_sessions()
    # An undo step taken during a run holds running = True (the panel said Pause, and the
    # first press of Grow only cleared it).
    clear_running_flags()


_object_count = [-1]


@persistent
def _depsgraph_post(_scene=None, depsgraph=None, *_args):
    # A deleted growth object's session is closed (its worker and memory
    # freed), a copied one gets its own. Cheap on every update: the objects
    # are only looked through when their number changed.
    try:
        n = len(bpy.data.objects)
        if n != _object_count[0]:
            _object_count[0] = n
            bridge.drop_orphan_sessions()
            bridge.separate_duplicates()
        # Apply Transform and Set Origin rewrite a growth object's mesh (and its matrix).
        for u in getattr(depsgraph, "updates", ()):
            if ((u.is_updated_geometry or u.is_updated_transform)
                    and isinstance(u.id, bpy.types.Object)):
                obj = u.id.original
                if bridge.is_growth(obj) and obj.library is None:
                    bridge.keep_transform(obj)
    except Exception as exc:  # a handler must not fail every update
        print(f"velogrow: {exc}")


def clear_running_flags():
    """running = False on every growth object without a live modal run."""
    for obj in bpy.data.objects:
        if (bridge.is_growth(obj) and obj.velogrow.running
                and operators_growth.live_run(obj.velogrow.uid) is None):
            obj.velogrow.running = False


_HANDLERS = (("load_pre", _load_pre), ("load_post", _load_post), ("save_pre", _save_pre),
             ("undo_post", _undo_post), ("redo_post", _undo_post),
             ("depsgraph_update_post", _depsgraph_post))


def _remove(name, fn):
    # By name too: a reloaded module's handlers are other function objects.
    lst = getattr(bpy.app.handlers, name)
    for h in list(lst):
        if h is fn or (getattr(h, "__module__", None) == fn.__module__
                       and getattr(h, "__name__", None) == fn.__name__):
            lst.remove(h)


def register():
    for name, fn in _HANDLERS:
        _remove(name, fn)
        getattr(bpy.app.handlers, name).append(fn)
    # bpy.data is not open to add-ons while they register: fill once it is.
    bpy.app.timers.register(fill_model_parameters, first_interval=0.0)


def unregister():
    """Stops the runs and stores every session's growth in its object, then
    closes the sessions (disabling the add-on loses nothing)."""
    for name, fn in _HANDLERS:
        _remove(name, fn)
    if bpy.app.timers.is_registered(fill_model_parameters):
        bpy.app.timers.unregister(fill_model_parameters)
    operators_growth.end_all_runs()
    try:
        bridge.save_all()
        clear_running_flags()
    except Exception as exc:  # never block disabling (e.g. data not accessible)
        print(f"velogrow: could not store the growth objects: {exc}")
    bridge.close_all()
    tick._runs.clear()
