// The Method folder of the panel, made from the core's option list (egomap.optionInfos, one list
// in core/include/egomap/retarget_options.h): a checkbox per bool, a slider per number over its
// range, each named and explained as the core names and explains it. `mode` and `debug` are not
// listed: the page shows both modes and needs the debug data for its overlays.
const PAGE_OWNED = new Set(['mode', 'debug']);

// Slider ends for a range: open ends move in by one step; an unbounded end stops at 100x the
// default.
function sliderRange(info) {
  const upper = Number.isFinite(info.max) ? info.max : 100 * Math.max(info.default, 1e-6);
  const span = upper - info.min;
  const step = info.type === 'int' ? 1 : span / 1000;
  return { min: info.min + (info.minExclusive ? step : 0),
    max: upper - (info.maxExclusive ? step : 0), step };
}

/**
 * Adds the folder to `gui`; `values` (an object with every option, e.g. egomap.defaultOptions())
 * is edited in place and `onChange(values)` runs after each edit.
 */
export function addMethodFolder(gui, optionInfos, values, onChange) {
  const folder = gui.addFolder('Method');
  for (const info of optionInfos) {
    if (PAGE_OWNED.has(info.name)) continue;
    let controller;
    if (info.type === 'bool') {
      controller = folder.add(values, info.name).onChange(() => onChange(values));
    } else {
      const { min, max, step } = sliderRange(info);
      controller = folder.add(values, info.name, min, max, step)
        .onFinishChange(() => onChange(values));
    }
    controller.name(info.name);
    // The core's one-line help as the tooltip.
    controller.domElement.title = `${info.help}${info.flag ? ` (CLI --${info.flag})` : ''}`;
  }
  return folder;
}
