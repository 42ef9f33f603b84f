#!/usr/bin/python3
"""Builds the tiny ONNX models the detect tests load (docs/detect.md, "Aviary ONNX
instance-segmentation layout"), with fixed weights: nothing is trained, so the files are
the same bytes on every run.

  colour_blobs.onnx   the documented layout: input `image` [1,3,H,W] (RGB, [0,1]); outputs
                      `scores` [1,3] and `masks` [1,3,H/2,W/2]. Instance slot 0 is whatever
                      is saturated red, 1 green, 2 blue: a 1x1 convolution scores how much a
                      pixel's colour exceeds the other two, a 3x3 box filter smooths it, a
                      sigmoid makes it a probability, a 2x2 average pool halves the resolution
                      (so the segmenter's resize to the frame is exercised) and a global max
                      pool gives each slot's score.
  wrong_outputs.onnx  the same graph with its mask output named `probabilities` and no
                      `scores`: the loader must refuse it.
  wrong_shape.onnx    `scores` left 4-D ([1,3,1,1]): the loader must refuse it.

Usage: /usr/bin/python3 scripts/make_test_onnx_model.py [OUT_DIR]
(default src/aviary/detect/testdata; needs Debian's python3-onnx).
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSET = 11  # OpenCV 4.6's ONNX importer supports every op used here at this opset


def colour_weights():
    # Slot k: 12 * colour_k - 6 * (the two other colours) - 3. Saturated colour k: +9
    # (probability 0.9999); grey, white or black: -3 (0.047).
    w = np.full((3, 3, 1, 1), -6.0, dtype=np.float32)
    for k in range(3):
        w[k, k, 0, 0] = 12.0
    b = np.full((3,), -3.0, dtype=np.float32)
    return w, b


def build(kind):
    w, b = colour_weights()
    box = np.full((3, 1, 3, 3), 1.0 / 9.0, dtype=np.float32)  # depthwise 3x3 mean
    inits = [
        numpy_helper.from_array(w, "colour_w"),
        numpy_helper.from_array(b, "colour_b"),
        numpy_helper.from_array(box, "box_w"),
    ]
    nodes = [
        helper.make_node("Conv", ["image", "colour_w", "colour_b"], ["logit"], kernel_shape=[1, 1]),
        helper.make_node("Conv", ["logit", "box_w"], ["smooth"], kernel_shape=[3, 3],
                         pads=[1, 1, 1, 1], group=3),
        helper.make_node("Sigmoid", ["smooth"], ["prob"]),
    ]
    mask_name = "probabilities" if kind == "wrong_outputs" else "masks"
    nodes.append(helper.make_node("AveragePool", ["prob"], [mask_name], kernel_shape=[2, 2],
                                  strides=[2, 2]))
    outputs = [helper.make_tensor_value_info(mask_name, TensorProto.FLOAT, [1, 3, "h", "w"])]
    if kind == "colour_blobs":
        nodes.append(helper.make_node("GlobalMaxPool", [mask_name], ["peak"]))
        nodes.append(helper.make_node("Flatten", ["peak"], ["scores"], axis=1))
        outputs.insert(0, helper.make_tensor_value_info("scores", TensorProto.FLOAT, [1, 3]))
    elif kind == "wrong_shape":
        nodes.append(helper.make_node("GlobalMaxPool", [mask_name], ["scores"]))
        outputs.insert(0, helper.make_tensor_value_info("scores", TensorProto.FLOAT, [1, 3, 1, 1]))
    graph = helper.make_graph(
        nodes, kind,
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, "H", "W"])],
        outputs, inits)
    model = helper.make_model(graph, producer_name="aviary scripts/make_test_onnx_model.py",
                              opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = 6
    onnx.checker.check_model(model)
    return model


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "src", "aviary",
                                                             "detect", "testdata")
    os.makedirs(out, exist_ok=True)
    for kind in ("colour_blobs", "wrong_outputs", "wrong_shape"):
        path = os.path.join(out, kind + ".onnx")
        with open(path, "wb") as f:
            f.write(build(kind).SerializeToString(deterministic=True))
        print(path)


if __name__ == "__main__":
    main()
