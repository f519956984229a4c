"""The Blender worker: renders the OSL shader with Cycles for the main process.

Standalone (standard library + ``bpy`` + NumPy < 2): run it with the Python of
``.venv-blender`` (``python _worker.py``) or with a Blender executable
(``blender -b --factory-startup --python _worker.py``). The main process talks to it by
files and JSON lines:

* every request is one JSON object on a line of stdin;
* every answer is one line ``@texsketch <json>`` on stdout (Blender's own messages go to
  stderr, so they never mix with answers).

Requests::

    {"op": "compile", "source": ".../x.osl", "oso": ".../x.oso"}
        -> {"ok": true} or {"ok": false, "error": "<the compiler's message>"}
    {"op": "render", "shader": ".../x.oso", "width": W, "height": H,
     "params": {"name": value, ...}, "textures": {"param": ".../a.npy", ...},
     "output": ".../out.npy"}
        -> {"ok": true, "seconds": t}; out.npy holds (H, W, 3) float32 RGB, row 0 on top
    {"op": "save", ... as for render but "blend": ".../x.blend" instead of "output"}
        -> {"ok": true}; the textures stay as EXR next to their .npy
    {"op": "quit"}

The scene is built once: a W x H plane seen by an orthographic camera so that every
render pixel centre lies on one texel centre (see ``osl/lib/pixel.h``), Cycles on the
CPU with OSL, 1 sample, a box filter of 0.01 px (the narrowest), the Standard view
transform and 32-bit float EXR output. Per image only the textures (``.npy`` arrays,
converted to float EXR next to them) and the shader parameters change.
"""

import json
import os
import sys
import tempfile
import time
import traceback
import warnings
from typing import TextIO

import numpy as np

PROTO: TextIO = sys.stdout  # main() makes it the real stdout, for answers only


def reply(**msg):
    PROTO.write("@texsketch " + json.dumps(msg) + "\n")
    PROTO.flush()


def setup_paths():
    """Put bpy's bundled modules (oslquery, OpenImageIO) on sys.path."""
    import bpy

    site = os.path.join(bpy.utils.resource_path("LOCAL"), "python", "lib",
                        f"python{sys.version_info[0]}.{sys.version_info[1]}", "site-packages")
    if os.path.isdir(site) and site not in sys.path:
        sys.path.append(site)


class CyclesScene:
    """The Cycles scene, built once and reused for every image."""

    def __init__(self, threads=0):
        self.build(threads)

    def build(self, threads):
        """(Re)build the scene from Blender's factory settings."""
        import bpy

        self.bpy = bpy
        bpy.ops.wm.read_factory_settings(use_empty=True)
        sc = bpy.context.scene
        sc.render.engine = "CYCLES"
        cy = sc.cycles
        cy.device = "CPU"
        cy.shading_system = True  # OSL
        cy.samples = 1
        cy.use_denoising = False
        cy.use_adaptive_sampling = False
        cy.pixel_filter_type = "BOX"
        cy.filter_width = 0.01
        cy.max_bounces = 0
        cy.seed = 0
        sc.render.resolution_percentage = 100
        sc.render.use_persistent_data = True
        if threads:
            sc.render.threads_mode = "FIXED"
            sc.render.threads = int(threads)
        sc.view_settings.view_transform = "Standard"
        sc.view_settings.look = "None"
        sc.view_settings.exposure = 0.0
        sc.view_settings.gamma = 1.0
        im = sc.render.image_settings
        im.file_format = "OPEN_EXR"
        im.color_depth = "32"
        im.exr_codec = "NONE"
        im.color_mode = "RGB"
        sc.render.film_transparent = False
        sc.world = None
        mesh = bpy.data.meshes.new("plane")
        mesh.from_pydata([(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)], [],
                         [(0, 1, 2, 3)])
        uv = mesh.uv_layers.new(name="UVMap")
        for loop, coord in zip(mesh.loops, [(0, 0), (1, 0), (1, 1), (0, 1)],
                               strict=True):
            uv.data[loop.index].uv = coord
        self.plane = bpy.data.objects.new("plane", mesh)
        sc.collection.objects.link(self.plane)
        cam = bpy.data.cameras.new("camera")
        cam.type = "ORTHO"
        self.camera = bpy.data.objects.new("camera", cam)
        self.camera.location = (0.0, 0.0, 10.0)
        sc.collection.objects.link(self.camera)
        sc.camera = self.camera
        mat = bpy.data.materials.new("texsketch")
        mat.use_nodes = True
        nt = mat.node_tree
        nt.nodes.clear()
        out = nt.nodes.new("ShaderNodeOutputMaterial")
        emit = nt.nodes.new("ShaderNodeEmission")
        emit.inputs["Strength"].default_value = 1.0
        self.script = nt.nodes.new("ShaderNodeScript")
        self.script.mode = "EXTERNAL"
        self.coords = nt.nodes.new("ShaderNodeTexCoord")
        self.emit = emit
        self.tree = nt
        nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])
        mesh.materials.append(mat)
        self.scene = sc
        self.shader = None
        self.threads = threads
        self.written = {}  # the socket values last written (setup)

    def use_shader(self, oso):
        if oso == self.shader:
            return
        self.script.mode = "EXTERNAL"
        self.script.filepath = oso
        self.written = {}
        self.update_script(oso)
        self.shader = oso

    def setup(self, req):
        """Resolution, plane, camera, shader, textures and parameters of one image."""
        w, h = int(req["width"]), int(req["height"])
        if req.get("shader"):
            self.use_shader(req["shader"])
        sc = self.scene
        sc.render.resolution_x, sc.render.resolution_y = w, h
        self.plane.scale = (w, h, 1.0)
        self.camera.data.ortho_scale = float(max(w, h))
        values = dict(req.get("params", {}))
        values.update(width=w, height=h)
        for name, path in req.get("textures", {}).items():
            values[name] = write_exr(np.load(path), path[:-4] + ".exr")
        # by identifier (the OSL parameter name); a socket's name is its label
        sockets = {s.identifier: s for s in self.script.inputs}
        for name, v in values.items():
            if name not in sockets:
                raise KeyError(f"shader has no parameter {name!r}")
            # any write, even of the same value, makes Cycles optimise and JIT-compile the
            # shader again (0.2-0.35 s CPU at 256²): write only what changed
            if self.written.get(name, self) == v:
                continue
            sock = sockets[name]
            kind = sock.bl_idname
            if kind == "NodeSocketInt":
                sock.default_value = int(v)
            elif kind == "NodeSocketBool":
                sock.default_value = bool(v)
            elif kind == "NodeSocketString":
                sock.default_value = str(v)
            else:
                sock.default_value = float(v)
            self.written[name] = v

    def save(self, req):
        """Save one image's scene as a self-contained .blend (open it in Blender, F12).

        The shader is an internal text datablock (its compiled bytecode is stored in the
        Script node); the textures are float EXR in ``textures/`` next to the .blend,
        named blend-relative (``//textures/...``: OSL's texture() reads files, and
        Cycles resolves ``//`` on the Script node's strings), and also packed into the
        .blend as images, so *Unpack Resources > Write Files to Current Directory*
        recreates them. The compositor applies §3.5 (masks, paper, region outlines, line art) from
        three more packed images, so F12 gives the final image. The scene is rebuilt
        afterwards, so the next render starts from the worker's own scene.
        """
        bpy = self.bpy
        blend = req["blend"]
        folder = os.path.join(os.path.dirname(blend), "textures")
        os.makedirs(folder, exist_ok=True)
        w, h = int(req["width"]), int(req["height"])
        try:
            text = bpy.data.texts.new("texsketch.osl")
            text.from_string(req["source"])
            self.use_internal(text)
            self.setup(dict(req, textures={}, shader=None))
            images = {}
            for name, path in {**req["textures"], **req["composite"]}.items():
                base = name.removesuffix("_tex")
                exr = write_exr(np.load(path), os.path.join(folder, base + ".exr"))
                img = bpy.data.images.load(exr)
                img.name = "texsketch_" + base
                img.colorspace_settings.name = "Non-Color"
                img.pack()
                img.use_fake_user = True  # the shader's textures have no node using them
                images[name] = img
            sockets = {s.identifier: s for s in self.script.inputs}
            for name in req["textures"]:
                sockets[name].default_value = "//textures/" + name.removesuffix("_tex") + ".exr"
            self.compositor(images)
            sc = self.scene
            sc.view_settings.view_transform = "Raw"  # the shader's colours are display values
            im = sc.render.image_settings
            im.file_format = "PNG"
            im.color_depth = "8"
            im.color_mode = "RGB"
            sc.render.filepath = "//texsketch_render.png"
            sc.render.resolution_x, sc.render.resolution_y = w, h
            bpy.context.preferences.filepaths.save_version = 0  # no texsketch.blend1
            bpy.ops.wm.save_as_mainfile(filepath=blend)
            for name, img in images.items():  # blend-relative, now that the .blend has a path
                img.filepath = "//textures/" + name.removesuffix("_tex") + ".exr"
                for packed in img.packed_files:  # where Unpack's "original location" writes
                    packed.filepath = img.filepath
            bpy.ops.wm.save_mainfile()
        finally:
            self.build(self.threads)

    def use_internal(self, text):
        """Make the Script node run the text datablock ``text`` (compiled, bytecode kept)."""
        self.script.mode = "INTERNAL"
        self.script.script = text
        self.written = {}
        self.update_script("internal shader")
        if not self.script.bytecode:
            raise RuntimeError("internal shader: no bytecode after compiling")
        self.shader = None

    def update_script(self, what):
        """Compile/load the Script node's shader (Cycles' own update) and wire it up."""
        from cycles import osl

        errors = []
        osl.update_script_node(self.script, lambda kind, msg: errors.append(msg)
                               if "ERROR" in kind else None)
        if errors or "UV" not in self.script.inputs or not len(self.script.outputs):
            raise RuntimeError(f"{what}: cannot load the shader ({'; '.join(errors)})")
        nt = self.tree
        nt.links.new(self.coords.outputs["UV"], self.script.inputs["UV"])
        nt.links.new(self.script.outputs[0], self.emit.inputs["Color"])

    def compositor(self, images):
        """§3.5 in the compositor: clip(((e3 c - e2) c + e1) c + paper) * keep * lines.

        ``images`` holds the packed ``masks`` (e1, -e2, e3), ``paper`` and ``post`` (keep,
        lines) maps of texsketch.compositing.composite_maps; c is the rendered colour.
        """
        bpy = self.bpy
        sc = self.scene
        ng = bpy.data.node_groups.new("texsketch compositing", "CompositorNodeTree")
        ng.interface.new_socket("Image", in_out="OUTPUT", socket_type="NodeSocketColor")
        nodes, links = ng.nodes, ng.links
        rl = nodes.new("CompositorNodeRLayers")
        rl.scene = sc

        def image(name):
            n = nodes.new("CompositorNodeImage")
            n.image = images[name]
            n.label = name
            sep = nodes.new("CompositorNodeSeparateColor")
            links.new(n.outputs["Image"], sep.inputs["Image"])
            return n, sep

        def vmath(op, a, b, c=None):
            n = nodes.new("ShaderNodeVectorMath")
            n.operation = op
            links.new(a, n.inputs[0])
            if isinstance(b, float):
                n.inputs[1].default_value = (b, b, b)
            else:
                links.new(b, n.inputs[1])
            if c is not None:
                links.new(c, n.inputs[2])
            return n.outputs[0]

        _, masks = image("masks")
        paper, _ = image("paper")
        _, post = image("post")
        c = rl.outputs["Image"]
        u = vmath("MULTIPLY_ADD", c, masks.outputs["Blue"], masks.outputs["Green"])
        u = vmath("MULTIPLY_ADD", u, c, masks.outputs["Red"])
        u = vmath("MULTIPLY_ADD", u, c, paper.outputs["Image"])
        u = vmath("MULTIPLY", u, post.outputs["Red"])
        u = vmath("MAXIMUM", vmath("MINIMUM", u, 1.0), 0.0)
        u = vmath("MULTIPLY", u, post.outputs["Green"])
        out = nodes.new("NodeGroupOutput")
        links.new(u, out.inputs["Image"])
        sc.compositing_node_group = ng
        sc.render.use_compositing = True

    def render(self, req):
        import OpenImageIO as oiio

        self.setup(req)
        sc = self.scene
        out = req["output"]
        exr = out[:-4] + "_render.exr"
        sc.render.filepath = exr
        self.bpy.ops.render.render(write_still=True)
        inp = oiio.ImageInput.open(exr)
        if inp is None:
            raise RuntimeError(f"render wrote no image ({oiio.geterror()})")
        rgb = np.asarray(inp.read_image("float"), np.float32)[..., :3]
        inp.close()
        os.remove(exr)
        np.save(out, np.ascontiguousarray(rgb))


def write_exr(arr, path):
    """(H, W) or (H, W, C) float array -> float EXR (row 0 = scanline 0, no compression)."""
    import OpenImageIO as oiio

    a = np.asarray(arr, np.float32)
    if a.ndim == 2:
        a = a[..., None]
    h, w, c = a.shape
    spec = oiio.ImageSpec(w, h, c, "float")
    spec.attribute("compression", "none")
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise RuntimeError(f"{path}: cannot write ({oiio.geterror()})")
    out.write_image(np.ascontiguousarray(a))
    out.close()
    return path


def compile_osl(req):
    """Compile one .osl with Blender's OSL compiler; the compiler's messages on failure."""
    import _cycles

    log = tempfile.TemporaryFile(mode="w+b")
    saved = os.dup(2)
    sys.stderr.flush()
    os.dup2(log.fileno(), 2)
    try:
        ok = _cycles.osl_compile(req["source"], req["oso"])
    finally:
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)
    log.seek(0)
    text = log.read().decode("utf-8", "replace").strip()
    log.close()
    if text:
        sys.stderr.write(text + "\n")
    return bool(ok), text


def main():
    global PROTO
    t0 = time.perf_counter()
    PROTO = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # everything Blender prints goes to stderr
    sys.stdout = sys.stderr
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    threads = int(os.environ.get("TEXSKETCH_BLENDER_THREADS", "0") or 0)
    try:
        import bpy

        setup_paths()
        scene = CyclesScene(threads)
    except Exception as e:  # noqa: BLE001 - reported to the main process
        reply(ok=False, error=f"cannot start Blender: {e}")
        return 1
    reply(ok=True, ready=True, blender=bpy.app.version_string,
          startup=time.perf_counter() - t0)
    for line in sys.stdin:
        line = line.strip()
        if not line:
            continue
        try:
            req = json.loads(line)
            op = req.get("op")
            t1 = time.perf_counter()
            if op == "quit":
                reply(ok=True)
                return 0
            if op == "compile":
                ok, text = compile_osl(req)
                reply(ok=ok, error=None if ok else (text or "compilation failed"), log=text)
            elif op == "render":
                scene.render(req)
                reply(ok=True, seconds=time.perf_counter() - t1)
            elif op == "save":
                scene.save(req)
                reply(ok=True)
            else:
                reply(ok=False, error=f"unknown op {op!r}")
        except Exception as e:  # noqa: BLE001 - reported to the main process
            traceback.print_exc()
            reply(ok=False, error=f"{type(e).__name__}: {e}")
    return 0


if __name__ == "__main__":
    code = main()
    sys.stderr.flush()
    os._exit(code)
