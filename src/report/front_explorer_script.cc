// The script of the explorable front, written here rather than vendored: a
// plotting library (Plotly, about 3.5 MB minified; uPlot and others are not
// packaged by Debian) would outweigh the data of a page many times, while
// what the page needs (two axes, a staircase, markers, wheel zoom, drag
// pan, a legend toggle, a panel of small envelope plots) is a few hundred
// lines of plain SVG and DOM calls that run from a file with no network.
#include "report/front_explorer_script.h"

#include <string>

#include "cleggtune/render/page_script.h"

namespace cleggtune::internal {
namespace {

// The figure's own parts, around the shared page_script pieces (the scope:
// page_script::kOpen; el, h: kDom; fmt, linTics: kNumbers).
const char* const kStyle = R"JS(  if (!document.getElementById('cg-explorer-style')) {
    h('style', {id: 'cg-explorer-style'}, document.head,
      '.cg-plot{max-width:100%;height:auto;cursor:grab;user-select:none;border:1px solid #ccc;background:#fff}' +
      '.cg-plot [data-rank]{cursor:pointer}.cg-tools button{margin-right:4px}' +
      '.cg-legend span{display:inline-block;margin:2px 12px 2px 0;cursor:pointer}' +
      '.cg-legend span.off{opacity:.35;text-decoration:line-through}' +
      '.cg-legend i{display:inline-block;width:12px;height:12px;border-radius:6px;margin-right:5px;vertical-align:-1px}' +
      '.cg-help{color:#555;font-size:90%}.cg-details{border-top:1px solid #ccc;margin-top:8px;padding-top:4px}' +
      '.cg-tables{display:flex;flex-wrap:wrap;gap:24px}.cg-tables table{margin:0}' +
      '.cg-details code{word-break:break-all}.cg-resp svg{margin:2px 8px 2px 0}');
  }
)JS";

const char* const kBody = R"JS(  // Tics in axis units (log10 of the value on a log axis).
  function tics(lo, hi, log) {
    if (!log) return linTics(lo, hi);
    var span = hi - lo, out = [];
    var mult = span < 1.2 ? [1, 1.5, 2, 3, 5, 7] : span < 3 ? [1, 2, 5] : [1];
    var step = span > 12 ? Math.ceil(span / 8) : 1;
    for (var d = Math.floor(lo); d <= Math.ceil(hi); d += step)
      mult.forEach(function (m) { var u = d + Math.log10(m); if (u >= lo && u <= hi) out.push(u); });
    if (out.length < 2)
      out = linTics(Math.pow(10, lo), Math.pow(10, hi)).filter(function (v) { return v > 0; }).map(Math.log10);
    return out;
  }

  // Unpack: the series' shared column names, its command, the signals' levels.
  var DIG = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';
  function levels(str, scale) {
    var out = [];
    for (var i = 0; i + 1 < str.length; i += 2) {
      if (str[i] === '.') { out.push(null); continue; }
      out.push((((DIG.indexOf(str[i]) * 64 + DIG.indexOf(str[i + 1])) / 4095) * 2 - 1) * scale);
    }
    return out;
  }
  function zip(names, v) {
    if (!v.length || typeof v[0] !== 'string') return v;
    return v.map(function (x, i) { return [names[i], x]; });
  }
  D.series.forEach(function (s) {
    s.points.forEach(function (p) {
      p.g = zip(s.gn, p.g);
      p.m = zip(s.mn, p.m);
      if (!p.c && s.cmd) p.c = s.cmd.split('{rank}').join(String(p.r));
      if (p.t) p.t.e.concat(p.t.u).forEach(function (g) { g.lo = levels(g.lo, g.s); g.hi = levels(g.hi, g.s); });
    });
  });

  var all = [], fit = [];
  D.series.forEach(function (s) {
    s.points.forEach(function (p) {
      if (p.x === null || p.y === null) return;
      all.push(p);
      if (s.stair) fit.push(p);
    });
  });
  if (!fit.length) fit = all;
  var logx = all.length > 0 && all.every(function (p) { return p.x > 0; });
  var logy = all.length > 0 && all.every(function (p) { return p.y > 0; });
  function ax(v, log) { return log ? Math.log10(v) : v; }
  function range(k, log) {
    var lo = Infinity, hi = -Infinity;
    fit.forEach(function (p) { var u = ax(p[k], log); if (isFinite(u)) { lo = Math.min(lo, u); hi = Math.max(hi, u); } });
    if (!(lo <= hi)) { lo = 0; hi = 1; }
    var pad = hi > lo ? 0.04 * (hi - lo) : (log ? 0.1 : (Math.abs(lo) || 1) * 0.1);
    return [lo - pad, hi + pad];
  }
  var home = {x: range('x', logx), y: range('y', logy)};
  var view = {x: home.x.slice(), y: home.y.slice()};
  var W = 900, H = 520, L = 85, R = W - 20, T = 36, B = H - 55;
  function px(v) { return L + (ax(v, logx) - view.x[0]) / (view.x[1] - view.x[0]) * (R - L); }
  function py(v) { return B - (ax(v, logy) - view.y[0]) / (view.y[1] - view.y[0]) * (B - T); }
  function r1(v) { return Math.round(v * 10) / 10; }

  var box = h('div', {'class': 'cg-box'}, root);
  var tools = h('div', {'class': 'cg-tools'}, box);
  var svg = el('svg', {width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, 'class': 'cg-plot', 'data-role': 'plot',
                       'font-family': 'DejaVu Sans, Helvetica, Arial, sans-serif', 'font-size': 12}, box);
  var clipId = root.id + '-clip';
  el('rect', {x: L, y: T, width: R - L, height: B - T}, el('clipPath', {id: clipId}, el('defs', {}, svg)));
  var layer = el('g', {}, svg);
  var legend = h('div', {'class': 'cg-legend'}, box);
  h('div', {'class': 'cg-help'}, box, 'Wheel or +/-: zoom; drag: pan; double-click or "reset view": refit. ' +
    'Click a legend entry to hide or show its series, a point to see its details. ' + (D.help || ''));
  var panel = h('div', {'class': 'cg-details', 'data-role': 'details'}, box,
                'Click a point of a front to see its details here.');
  var sel = null, moved = false;

  function zoom(f, cx, cy) {
    [['x', cx], ['y', cy]].forEach(function (a) {
      var v = view[a[0]], c = a[1] === undefined ? (v[0] + v[1]) / 2 : a[1];
      view[a[0]] = [c + (v[0] - c) * f, c + (v[1] - c) * f];
    });
    draw();
  }
  [['+', function () { zoom(1 / 1.5); }], ['\u2212', function () { zoom(1.5); }],
   ['reset view', function () { view = {x: home.x.slice(), y: home.y.slice()}; draw(); }]].forEach(function (b) {
    h('button', {type: 'button', 'data-role': b[0] === '+' ? 'zoom-in' : b[0] === 'reset view' ? 'reset' : 'zoom-out'},
      tools, b[0]).addEventListener('click', b[1]);
  });

  function draw() {
    while (layer.firstChild) layer.removeChild(layer.firstChild);
    el('text', {x: (L + R) / 2, y: 22, 'text-anchor': 'middle', 'font-size': 14}, layer, D.title);
    var grid = el('g', {stroke: '#dddddd'}, layer), labels = el('g', {}, layer);
    tics(view.x[0], view.x[1], logx).forEach(function (u) {
      var x = r1(L + (u - view.x[0]) / (view.x[1] - view.x[0]) * (R - L));
      el('line', {x1: x, x2: x, y1: T, y2: B}, grid);
      el('text', {x: x, y: B + 17, 'text-anchor': 'middle'}, labels, fmt(logx ? Math.pow(10, u) : u));
    });
    tics(view.y[0], view.y[1], logy).forEach(function (u) {
      var y = r1(B - (u - view.y[0]) / (view.y[1] - view.y[0]) * (B - T));
      el('line', {x1: L, x2: R, y1: y, y2: y}, grid);
      el('text', {x: L - 6, y: y + 4, 'text-anchor': 'end'}, labels, fmt(logy ? Math.pow(10, u) : u));
    });
    el('rect', {x: L, y: T, width: R - L, height: B - T, fill: 'none', stroke: 'black'}, layer);
    el('text', {x: (L + R) / 2, y: H - 15, 'text-anchor': 'middle'}, layer, D.x + (logx ? ' (log scale)' : ''));
    el('text', {transform: 'translate(20,' + (T + B) / 2 + ') rotate(-90)', 'text-anchor': 'middle'}, layer,
       D.y + (logy ? ' (log scale)' : ''));
    var off = 0;
    D.series.forEach(function (s, si) {
      var g = el('g', {'data-series-group': s.key, fill: s.colour}, layer);
      if (s.hidden) { g.setAttribute('style', 'display:none'); g.setAttribute('data-hidden', '1'); }
      var pts = s.points.filter(function (p) { return p.x !== null && p.y !== null; });
      if (s.stair && pts.length > 1) {
        var d = 'M' + r1(px(pts[0].x)) + ',' + r1(py(pts[0].y));
        for (var k = 1; k < pts.length; ++k) d += ' H' + r1(px(pts[k].x)) + ' V' + r1(py(pts[k].y));
        var path = el('path', {d: d, fill: 'none', stroke: s.colour, 'stroke-width': 1.3, 'clip-path': 'url(#' + clipId + ')'}, g);
        if (s.dashed) path.setAttribute('stroke-dasharray', '5,3');
      }
      s.points.forEach(function (p, k) {
        if (p.x === null || p.y === null) return;
        var x = px(p.x), y = py(p.y), inside = x >= L - 1 && x <= R + 1 && y >= T - 1 && y <= B + 1, e;
        var picked = sel && sel[0] === si && sel[1] === k;
        if (!inside && s.stair) return;
        if (!inside) {
          // Off the axes: an arrow at the edge pointing towards it, and its label.
          var cx = Math.min(Math.max(x, L + 8), R - 8), cy = Math.min(Math.max(y, T + 8), B - 8);
          var a = Math.atan2(y - cy, x - cx), c = Math.cos(a), sn = Math.sin(a);
          e = el('polygon', {points: [[cx + 8 * c, cy + 8 * sn], [cx - 6 * c - 5 * sn, cy - 6 * sn + 5 * c],
                                      [cx - 6 * c + 5 * sn, cy - 6 * sn - 5 * c]].map(function (q) { return r1(q[0]) + ',' + r1(q[1]); }).join(' '),
                             stroke: 'black'}, g);
          // Labels of several off-axis markers stacked, not drawn over each other.
          var dy = (cy > (T + B) / 2 ? -10 - 14 * off : 16 + 14 * off);
          ++off;
          el('text', {x: cx + (cx > (L + R) / 2 ? -12 : 12), y: cy + dy,
                      'text-anchor': cx > (L + R) / 2 ? 'end' : 'start', 'font-size': 11, fill: '#333'}, g,
             p.l + ' off the axes (' + fmt(p.x) + ', ' + fmt(p.y) + ')');
        } else if (s.square) {
          e = el('rect', {x: r1(x - 5), y: r1(y - 5), width: 10, height: 10, stroke: 'black'}, g);
        } else {
          e = el('circle', {cx: r1(x), cy: r1(y), r: p.k ? 7 : 3.5}, g);
          if (p.k) { e.setAttribute('fill-opacity', '0.5'); e.setAttribute('stroke', 'black'); }
          else if (s.dashed) { e.setAttribute('fill', 'white'); e.setAttribute('stroke', s.colour); }
        }
        if (picked) { e.setAttribute('stroke', 'black'); e.setAttribute('stroke-width', '2.5'); }
        e.setAttribute('data-series', s.key);
        e.setAttribute('data-rank', p.r);
        el('title', {}, e, p.l);
        e.addEventListener('click', function (ev) { ev.stopPropagation(); if (!moved) select(si, k); });
      });
    });
  }

  D.series.forEach(function (s) {
    var item = h('span', {'data-legend': s.key, 'class': s.hidden ? 'off' : '', title: 'click: hide or show'}, legend);
    h('i', {style: (s.dashed ? 'border:2px solid ' + s.colour + ';width:8px;height:8px' : 'background:' + s.colour) +
                   (s.square ? ';border-radius:0' : '')}, item);
    item.appendChild(document.createTextNode(s.name));
    item.addEventListener('click', function () {
      s.hidden = !s.hidden;
      item.className = s.hidden ? 'off' : '';
      draw();
    });
  });

  function table(parent, head, rows, attr) {
    var t = h('table', {}, parent), tr = h('tr', {}, t);
    h('th', {}, tr, head[0]);
    h('th', {}, tr, head[1]);
    rows.forEach(function (r) {
      var row = h('tr', {}, t), a = {};
      h('td', {}, row, r[0]);
      a[attr] = r[0];
      h('td', a, row, r[1]);
    });
  }
  function small(parent, title, sigs, cols, t0, t1, limit) {
    var w = 430, hh = 165, l = 58, r = w - 10, t = 22, b = hh - 24, ymax = 0;
    sigs.forEach(function (g) {
      g.lo.concat(g.hi).forEach(function (q) { if (q !== null) ymax = Math.max(ymax, Math.abs(q)); });
    });
    var peak = ymax;
    if (limit !== null && isFinite(limit)) ymax = Math.max(ymax, limit);
    ymax = ymax > 0 ? ymax * 1.1 : 1;
    var s = el('svg', {width: w, height: hh, viewBox: '0 0 ' + w + ' ' + hh, 'font-size': 10,
                       'font-family': 'DejaVu Sans, Helvetica, Arial, sans-serif', 'data-signal': sigs.map(function (g) { return g.n; }).join(' ')}, parent);
    function X(v) { return r1(l + (v - t0) / ((t1 - t0) || 1) * (r - l)); }
    function Y(v) { return r1(b - (v + ymax) / (2 * ymax) * (b - t)); }
    var grid = el('g', {stroke: '#e3e3e3'}, s);
    linTics(t0, t1).forEach(function (v) { el('line', {x1: X(v), x2: X(v), y1: t, y2: b}, grid); el('text', {x: X(v), y: b + 12, 'text-anchor': 'middle'}, s, fmt(v)); });
    linTics(-ymax, ymax).forEach(function (v) { el('line', {x1: l, x2: r, y1: Y(v), y2: Y(v)}, grid); el('text', {x: l - 4, y: Y(v) + 3, 'text-anchor': 'end'}, s, fmt(v)); });
    el('rect', {x: l, y: t, width: r - l, height: b - t, fill: 'none', stroke: '#888'}, s);
    if (limit !== null && isFinite(limit)) {
      [limit, -limit].forEach(function (v) { el('line', {x1: l, x2: r, y1: Y(v), y2: Y(v), stroke: '#d62728', 'stroke-dasharray': '4,3'}, s); });
    }
    sigs.forEach(function (g, i) {
      var n = g.lo.length, up = [], down = [];
      for (var k = 0; k < n; ++k) {
        if (g.lo[k] === null || g.hi[k] === null) continue;
        var tk = t0 + (k + 0.5) / n * (t1 - t0);
        up.push(X(tk) + ',' + Y(g.hi[k]));
        down.unshift(X(tk) + ',' + Y(g.lo[k]));
      }
      el('polygon', {points: up.concat(down).join(' '), fill: cols[i], 'fill-opacity': 0.35, stroke: cols[i], 'stroke-width': 0.8}, s);
    });
    el('text', {x: l, y: 14, 'font-size': 11}, s, title + ': peak ' + fmt(peak) +
       (limit !== null && isFinite(limit) ? ', limit ' + fmt(limit) + ' (dashed)' + (peak >= 0.999 * limit ? ': at the limit' : '') : ', no limit'));
    if (sigs.length > 1) sigs.forEach(function (g, i) { el('text', {x: r - 4 - 40 * (sigs.length - 1 - i), y: 14, fill: cols[i], 'text-anchor': 'end', 'font-size': 11}, s, g.n); });
  }
  function response(parent, tr) {
    h('h4', {}, parent, 'Time response' + (D.resp ? ' (' + D.resp + ')' : '') +
      ': min and max over each of ' + (tr.e.length ? tr.e[0].lo.length : 0) + ' intervals of time (s)');
    var div = h('div', {'class': 'cg-resp'}, parent);
    if (tr.e.length) small(div, 'error per axis (m)', tr.e, ['#1f77b4', '#d62728', '#2ca02c'], tr.t0, tr.t1, null);
    tr.u.forEach(function (g) { small(div, g.n + ' (' + g.u + ')', [g], ['#444444'], tr.t0, tr.t1, g.L); });
  }
  function select(si, k) {
    sel = [si, k];
    draw();
    var s = D.series[si], p = s.points[k];
    panel.textContent = '';
    panel.setAttribute('data-selected', s.key + ' ' + p.r);
    h('h3', {}, panel, p.l);
    if (p.n) h('p', {}, panel, p.n);
    var tables = h('div', {'class': 'cg-tables'}, panel);
    if (p.g.length) table(tables, ['gain', 'value'], p.g, 'data-gain');
    if (p.m.length) table(tables, ['metric', 'value'], p.m, 'data-metric');
    if (p.c) { var pc = h('p', {}, panel, 'Pick it: '); h('code', {'data-role': 'pick'}, pc, p.c); }
    if (p.t) response(panel, p.t);
    else h('p', {'class': 'cg-help'}, panel, 'No time response in the page for this point: the page carries ' +
           'those of some points spread over each front and of the knee. Pick it and run `cleggtune simulate` on ' +
           'the picked study to see it.');
  }

  var drag = null;
  function data(ev) {
    var b = svg.getBoundingClientRect(), sx = W / (b.width || W), sy = H / (b.height || H);
    var x = (ev.clientX - b.left) * sx, y = (ev.clientY - b.top) * sy;
    return [view.x[0] + (x - L) / (R - L) * (view.x[1] - view.x[0]), view.y[0] + (B - y) / (B - T) * (view.y[1] - view.y[0]), x, y];
  }
  svg.addEventListener('wheel', function (ev) {
    ev.preventDefault();
    var d = data(ev);
    zoom(ev.deltaY < 0 ? 1 / 1.25 : 1.25, d[0], d[1]);
  }, {passive: false});
  svg.addEventListener('mousedown', function (ev) { drag = {d: data(ev), x: view.x.slice(), y: view.y.slice()}; moved = false; });
  window.addEventListener('mousemove', function (ev) {
    if (!drag) return;
    var d = data(ev), dx = (d[2] - drag.d[2]) / (R - L) * (drag.x[1] - drag.x[0]), dy = (d[3] - drag.d[3]) / (B - T) * (drag.y[1] - drag.y[0]);
    if (Math.abs(d[2] - drag.d[2]) + Math.abs(d[3] - drag.d[3]) > 3) moved = true;
    if (!moved) return;
    view.x = [drag.x[0] - dx, drag.x[1] - dx];
    view.y = [drag.y[0] + dy, drag.y[1] + dy];
    draw();
  });
  window.addEventListener('mouseup', function () { drag = null; setTimeout(function () { moved = false; }, 0); });
  svg.addEventListener('dblclick', function () { view = {x: home.x.slice(), y: home.y.slice()}; draw(); });
  draw();
  root.setAttribute('data-ready', '1');
})();
)JS";

}  // namespace

const std::string& ExplorerScript() {
  static const std::string script =
      std::string(page_script::kOpen) + page_script::kDom + kStyle + page_script::kNumbers + kBody;
  return script;
}

}  // namespace cleggtune::internal
