#!/usr/bin/env python3
"""Writes tests/corpus/bad/: small malformed files, all generated here (our own files).

Run from anywhere: `python3 tests/corpus/make_bad_corpus.py`. The expected error of each file is in
tests/corpus/bad/expected.json (hand-written, checked by tests/bad_corpus_test.cc and
tests/node/bad_corpus.test.mjs); this script only writes the data files. docs/hardening.md.
"""
import base64
import json
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bad")

# A small humanoid (VRM names, metres): name, parent index, translation from the parent.
HUMANOID = [
    ("hips", -1, (0.0, 1.0, 0.0)),
    ("spine", 0, (0.0, 0.1, 0.0)),
    ("chest", 1, (0.0, 0.13, 0.0)),
    ("neck", 2, (0.0, 0.25, 0.0)),
    ("head", 3, (0.0, 0.09, 0.0)),
    ("leftUpperArm", 2, (0.18, 0.2, 0.0)),
    ("leftLowerArm", 5, (0.28, 0.0, 0.0)),
    ("leftHand", 6, (0.25, 0.0, 0.0)),
    ("rightUpperArm", 2, (-0.18, 0.2, 0.0)),
    ("rightLowerArm", 8, (-0.28, 0.0, 0.0)),
    ("rightHand", 9, (-0.25, 0.0, 0.0)),
    ("leftUpperLeg", 0, (0.09, -0.05, 0.0)),
    ("leftLowerLeg", 11, (0.0, -0.42, 0.0)),
    ("leftFoot", 12, (0.0, -0.42, 0.0)),
    ("rightUpperLeg", 0, (-0.09, -0.05, 0.0)),
    ("rightLowerLeg", 14, (0.0, -0.42, 0.0)),
    ("rightFoot", 15, (0.0, -0.42, 0.0)),
]


def write(name, data):
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)


def gltf_nodes(skeleton=HUMANOID):
    nodes = []
    for i, (name, _, t) in enumerate(skeleton):
        node = {"name": name, "translation": list(t)}
        children = [j for j, (_, p, _) in enumerate(skeleton) if p == i]
        if children:
            node["children"] = children
        nodes.append(node)
    return nodes


def gltf_doc(nodes, **extra):
    doc = {"asset": {"version": "2.0", "generator": "egomap make_bad_corpus.py"},
           "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes}
    doc.update(extra)
    return doc


def data_uri(blob):
    return "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")


def gltf_text(doc):
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def glb(doc, bin_blob=b"", json_len_delta=0, total_len_delta=0, bin_len_delta=0, magic=b"glTF"):
    """A .glb whose header / chunk lengths can be made to lie by the deltas."""
    text = json.dumps(doc, allow_nan=False).encode("utf-8")
    text += b" " * ((4 - len(text) % 4) % 4)
    body = struct.pack("<II", len(text) + json_len_delta, 0x4E4F534A) + text
    if bin_blob:
        blob = bin_blob + b"\0" * ((4 - len(bin_blob) % 4) % 4)
        body += struct.pack("<II", len(blob) + bin_len_delta, 0x004E4942) + blob
    return magic + struct.pack("<II", 2, 12 + len(body) + total_len_delta) + body


def animated_doc(times, rotations):
    """Humanoid with one rotation track on leftLowerArm, data in an embedded buffer."""
    tblob = struct.pack("<%df" % len(times), *times)
    rblob = struct.pack("<%df" % (4 * len(rotations)), *[c for q in rotations for c in q])
    blob = tblob + rblob
    return gltf_doc(
        gltf_nodes(),
        buffers=[{"byteLength": len(blob), "uri": data_uri(blob)}],
        bufferViews=[{"buffer": 0, "byteOffset": 0, "byteLength": len(tblob)},
                     {"buffer": 0, "byteOffset": len(tblob), "byteLength": len(rblob)}],
        accessors=[{"bufferView": 0, "componentType": 5126, "count": len(times), "type": "SCALAR",
                    "min": [min(times)], "max": [max(times)]},
                   {"bufferView": 1, "componentType": 5126, "count": len(rotations),
                    "type": "VEC4"}],
        animations=[{"name": "bad", "samplers": [{"input": 0, "output": 1}],
                     "channels": [{"sampler": 0, "target": {"node": 6, "path": "rotation"}}]}])


def mesh_doc(positions, indices, count_override=None, index_count_override=None):
    """A humanoid plus an unskinned triangle mesh on the hips."""
    pblob = struct.pack("<%df" % (3 * len(positions)), *[c for p in positions for c in p])
    iblob = struct.pack("<%dH" % len(indices), *indices)
    iblob += b"\0" * ((4 - len(iblob) % 4) % 4)
    blob = pblob + iblob
    nodes = gltf_nodes()
    nodes[0]["mesh"] = 0
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    return gltf_doc(
        nodes,
        buffers=[{"byteLength": len(blob), "uri": data_uri(blob)}],
        bufferViews=[{"buffer": 0, "byteOffset": 0, "byteLength": len(pblob)},
                     {"buffer": 0, "byteOffset": len(pblob), "byteLength": 2 * len(indices)}],
        accessors=[{"bufferView": 0, "componentType": 5126,
                    "count": count_override if count_override is not None else len(positions),
                    "type": "VEC3", "min": lo, "max": hi},
                   {"bufferView": 1, "componentType": 5123,
                    "count": index_count_override if index_count_override is not None
                    else len(indices), "type": "SCALAR"}],
        meshes=[{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}])


def bvh(skeleton=HUMANOID, frames=None, frame_count=None, frame_time="0.033333",
        offsets=None, channels_override=None):
    """A BVH (centimetres) of the skeleton; frames: list of value lists (default: one zero frame)."""
    lines = ["HIERARCHY"]
    children = {i: [j for j, (_, p, _) in enumerate(skeleton) if p == i]
                for i in range(len(skeleton))}
    nchannels = 0
    # Iterative depth-first walk (open, then close after the children).
    stack = [("open", 0, 0)]
    while stack:
        kind, i, depth = stack.pop()
        pad = "\t" * depth
        if kind == "close":
            lines.append(pad + "}")
            continue
        name, parent, t = skeleton[i]
        if offsets and name in offsets:
            t = offsets[name]
        lines.append(pad + ("ROOT " if parent < 0 else "JOINT ") + name)
        lines.append(pad + "{")
        lines.append(pad + "\tOFFSET %s %s %s" % tuple(
            v if isinstance(v, str) else "%g" % (100 * v) for v in t))
        if channels_override and name in channels_override:
            if channels_override[name]:
                lines.append(pad + "\t" + channels_override[name])
                nchannels += int(channels_override[name].split()[1])
        elif parent < 0:
            lines.append(pad + "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
                         "Yrotation")
            nchannels += 6
        else:
            lines.append(pad + "\tCHANNELS 3 Zrotation Xrotation Yrotation")
            nchannels += 3
        if not children[i]:
            lines += [pad + "\tEnd Site", pad + "\t{", pad + "\t\tOFFSET 0 5 0", pad + "\t}"]
        stack.append(("close", i, depth))
        for c in reversed(children[i]):
            stack.append(("open", c, depth + 1))
    if frames is None:
        frames = [["0"] * nchannels]
        frames[0][1] = "100"
    lines.append("MOTION")
    lines.append("Frames: %d" % (len(frames) if frame_count is None else frame_count))
    lines.append("Frame Time: " + frame_time)
    for f in frames:
        lines.append(" ".join(f))
    return "\n".join(lines) + "\n", nchannels


def main():
    os.makedirs(OUT, exist_ok=True)
    humanoid = gltf_doc(gltf_nodes())

    # --- glb container -------------------------------------------------------------------------
    good_glb = glb(humanoid)
    write("empty.glb", b"")
    write("truncated_header.glb", good_glb[:7])
    write("truncated.glb", good_glb[: len(good_glb) // 2])
    write("wrong_magic.glb", glb(humanoid, magic=b"glTX"))
    write("glb_version_1.glb", b"glTF" + struct.pack("<I", 1) + good_glb[8:])
    write("glb_total_length_lies.glb", glb(humanoid, total_len_delta=4096))
    write("glb_json_chunk_length_lies.glb", glb(humanoid, json_len_delta=1 << 20))
    # The BIN chunk holds 40 bytes; the buffer and its views claim 4096.
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    blob = struct.pack("<10f", 0, 1, 0, 0, 0, 1, 0, 0, 0, 1)
    doc["buffers"] = [{"byteLength": 4096}]
    doc["bufferViews"][1]["byteLength"] = 4088
    doc["accessors"][1]["count"] = 255
    write("glb_bin_chunk_too_short.glb", glb(doc, bin_blob=blob))
    write("glb_bin_chunk_length_lies.glb", glb(doc, bin_blob=blob, bin_len_delta=1 << 24))

    # --- glTF JSON ------------------------------------------------------------------------------
    write("not_json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [ {\"name\": \"hips\",\n")
    write("deep_nesting.gltf", "{\"asset\": " + "[" * 100000 + "]" * 100000 + "}")
    write("gltf_version_3.gltf", gltf_text(dict(humanoid, asset={"version": "3.0"})))
    nodes = gltf_nodes()
    nodes[4]["children"] = [99]
    write("node_child_out_of_range.gltf", gltf_text(gltf_doc(nodes)))
    nodes = gltf_nodes()
    nodes[4]["children"] = [0]  # head -> hips: a cycle
    write("cyclic_node_graph.gltf", gltf_text(gltf_doc(nodes)))
    nodes = gltf_nodes()
    nodes[10]["children"] = [13]  # leftFoot is also a child of rightHand
    write("node_two_parents.gltf", gltf_text(gltf_doc(nodes)))
    nodes = gltf_nodes()
    nodes[0]["translation"] = [0.0, 123456.0, 0.0]  # JSON cannot spell NaN; 1e999 reads as inf
    write("inf_node_translation.gltf", gltf_text(gltf_doc(nodes)).replace("123456.0", "1e999"))
    nodes = gltf_nodes()
    nodes[5]["translation"] = [123456.0, 0.0, 0.0]  # a NaN literal (not JSON, some exporters)
    write("nan_node_translation.gltf", gltf_text(gltf_doc(nodes)).replace("123456.0", "NaN"))
    nodes = gltf_nodes()
    nodes[5]["rotation"] = [0.0, 0.0, 0.0, 0.0]
    write("zero_quaternion_rotation.gltf", gltf_text(gltf_doc(nodes)))
    nodes = gltf_nodes()
    nodes[5]["scale"] = [0.0, 0.0, 0.0]
    write("zero_scale.gltf", gltf_text(gltf_doc(nodes)))
    write("no_nodes.gltf", gltf_text({"asset": {"version": "2.0"}}))
    write("non_humanoid.gltf", gltf_text(gltf_doc(gltf_nodes(
        [("root", -1, (0, 0, 0)), ("a", 0, (0, 1, 0)), ("b", 1, (0, 1, 0))]))))

    # Skin whose joints are not all in the scene: node 17 is an orphan outside scene 0.
    nodes = gltf_nodes() + [{"name": "orphan", "translation": [0, 0, 0]}]
    write("skin_joint_not_in_scene.gltf", gltf_text(gltf_doc(
        nodes, skins=[{"joints": [0, 1, 17]}])))
    write("skin_joint_out_of_range.gltf", gltf_text(gltf_doc(
        gltf_nodes(), skins=[{"joints": [0, 1, 4242]}])))

    # Buffers, views, accessors.
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    doc["bufferViews"][1]["byteLength"] = 4096
    write("bufferview_longer_than_buffer.gltf", gltf_text(doc))
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    doc["accessors"][1]["count"] = 1000
    write("accessor_longer_than_bufferview.gltf", gltf_text(doc))
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    doc["accessors"][1]["count"] = 4611686018427387904  # 2^62: count * 16 overflows 64 bits
    write("accessor_count_overflow.gltf", gltf_text(doc))
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    doc["bufferViews"][1]["byteStride"] = 4  # stride smaller than one VEC4 element
    write("accessor_stride_too_small.gltf", gltf_text(doc))
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@not base64@@@"
    write("bad_data_uri.gltf", gltf_text(doc))
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    doc["buffers"][0] = {"byteLength": 48, "uri": "missing_sibling.bin"}
    write("missing_external_buffer.gltf", gltf_text(doc))

    # Keyframes: NaN / Inf live in the binary buffer.
    nan = float("nan")
    inf = float("inf")
    write("nan_keyframe_rotation.gltf", gltf_text(animated_doc(
        [0.0, 1.0], [(0, 0, 0, 1), (nan, 0, 0, 1)])))
    doc = animated_doc([0.0, 1.0], [(0, 0, 0, 1), (0, 0, 0, 1)])
    blob = struct.pack("<2f", 0.0, inf) + struct.pack("<8f", 0, 0, 0, 1, 0, 0, 0, 1)
    doc["buffers"][0]["uri"] = data_uri(blob)
    write("inf_keyframe_time.gltf", gltf_text(doc))
    write("decreasing_keyframe_times.gltf", gltf_text(animated_doc(
        [1.0, 0.0], [(0, 0, 0, 1), (0, 0, 0, 1)])))

    # Meshes.
    tri = [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0)]
    write("index_out_of_range.gltf", gltf_text(mesh_doc(tri, [0, 1, 99])))
    # Degenerate (zero-area) triangles: valid data, the character must still build (see
    # expected.json): the calibration ignores triangles without area.
    write("degenerate_triangles.gltf", gltf_text(mesh_doc(
        [(0, 1, 0), (0, 1, 0), (0, 1, 0), (0.1, 1, 0), (0.2, 1, 0)], [0, 1, 2, 2, 3, 4])))
    write("index_count_not_multiple_of_3.gltf", gltf_text(mesh_doc(tri, [0, 1, 2, 0])))

    # --- BVH ------------------------------------------------------------------------------------
    text, n = bvh()
    write("bvh_truncated_hierarchy.bvh", text[: len(text) // 3])
    write("bvh_million_frames_no_data.bvh", bvh(frame_count=1000000)[0])
    write("bvh_frames_over_limit.bvh", bvh(frame_count=2000000000)[0])
    write("bvh_wrong_value_count.bvh", bvh(frames=[["0"] * (n - 5)] * 2)[0])
    write("bvh_missing_channels.bvh", bvh(channels_override={"leftLowerArm": ""})[0])
    write("bvh_bad_channel_name.bvh", bvh(channels_override={
        "leftLowerArm": "CHANNELS 3 Zrotation Xrotation Wrotation"})[0])
    write("bvh_unbalanced_braces.bvh", text.replace("End Site\n\t\t\t\t\t{", "End Site\n", 1))
    frame = ["0"] * n
    frame[1] = "100"
    frame[20] = "nan"
    write("bvh_nan_keyframe.bvh", bvh(frames=[frame])[0])
    frame = ["0"] * n
    frame[1] = "1e999"
    write("bvh_inf_keyframe.bvh", bvh(frames=[frame])[0])
    write("bvh_inf_offset.bvh", bvh(offsets={"spine": (0.0, "1e999", 0.0)})[0])
    write("bvh_nan_offset.bvh", bvh(offsets={"leftHand": ("nan", 0.0, 0.0)})[0])
    write("bvh_negative_frame_time.bvh", bvh(frame_time="-0.1")[0])
    write("bvh_no_motion.bvh", text.split("MOTION")[0])
    # Deeply nested joints: more than LoadLimits::maxJoints (4096), never recursion.
    deep = ["HIERARCHY", "ROOT j0", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for i in range(1, 5000):
        deep += ["JOINT j%d" % i, "{", "OFFSET 0 1 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    deep += ["}"] * 5000
    write("bvh_deep_nesting.bvh", "\n".join(deep) + "\nMOTION\nFrames: 0\nFrame Time: 0.1\n")
    write("bvh_non_humanoid.bvh", bvh(skeleton=[("root", -1, (0, 0, 0)), ("a", 0, (0, 0.5, 0)),
                                                 ("b", 1, (0, 0.5, 0))])[0])
    # Zero-length bone: leftLowerArm at the same place as leftUpperArm (the elbow on the
    # shoulder). Must load, build and retarget without NaN (expected.json: ok).
    write("bvh_zero_length_bone.bvh", bvh(offsets={"leftLowerArm": (0.0, 0.0, 0.0)})[0])

    # --- measurements / calibration / mapping JSON --------------------------------------------
    write("measurements_negative_radius.json", json.dumps(
        {"height": 1.75, "upperArmRadius": -0.04}) + "\n")
    write("measurements_not_object.json", "[1.75, 0.5]\n")
    write("measurements_string_height.json", "{\"height\": \"tall\"}\n")
    write("measurements_inf_height.json", "{\"height\": 1e999}\n")
    write("measurements_deep_nesting.json", "[" * 100000 + "]" * 100000)
    write("calibration_nan_radius.json", "{\"capsuleRadius\": {\"leftUpperArm\": NaN}}\n")
    write("calibration_inf_radius.json", "{\"capsuleRadius\": {\"leftUpperArm\": 1e999}}\n")
    write("calibration_deep_nesting.json", "{\"capsuleRadius\": " + "[" * 100000)
    write("calibration_not_object.json", "42\n")
    # From the valid seed (the performer's calibration): one radius negative, one vertex gone.
    with open(os.path.join(os.path.dirname(OUT), "seeds", "calibration_performer.json")) as f:
        calibration = json.load(f)
    calibration["capsuleRadius"]["leftLowerLeg"] = -0.05
    write("calibration_negative_radius.json", json.dumps(calibration, indent=1) + "\n")
    calibration["capsuleRadius"]["leftLowerLeg"] = 0.05
    del calibration["trunkVertices"]["navel"]
    write("calibration_missing_vertex.json", json.dumps(calibration, indent=1) + "\n")
    write("mapping_unknown_bone.json", json.dumps({"leftElbowPit": "Bip01 L Forearm"}) + "\n")
    write("mapping_non_string.json", json.dumps({"leftLowerArm": 7}) + "\n")
    write("mapping_deep_nesting.json", "{\"hips\": " + "[" * 100000 + "]" * 100000 + "}")


if __name__ == "__main__":
    main()
