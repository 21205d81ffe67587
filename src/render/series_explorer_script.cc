// The script of the explorable time series, written here rather than
// vendored (as the front explorer's, report/front_explorer_script.cc: a
// plotting library would outweigh the page's data): panels of polylines,
// bands and limit lines on one shared time axis, wheel zoom, drag pan, a
// legend toggle and a readout, in plain SVG and DOM calls that run from a
// file with no network. The scope (root, D), el, h, fmt and linTics are
// page_script's.
#include "render/series_explorer_script.h"

#include <string>

#include "cleggtune/render/page_script.h"

namespace cleggtune::internal {
namespace {

const char* const kStyle = R"JS(  if (!document.getElementById('cg-series-style')) {
    h('style', {id: 'cg-series-style'}, document.head,
      '.cg-panel{display:block;max-width:100%;height:auto;cursor:crosshair;user-select:none;border:1px solid #ccc;' +
      'background:#fff;margin:0 0 2px 0}.cg-series .cg-tools button{margin-right:4px}' +
      '.cg-series .cg-title{font-weight:bold;margin:4px 0}' +
      '.cg-series .cg-legend span{display:inline-block;margin:2px 14px 2px 0;cursor:pointer}' +
      '.cg-series .cg-legend span.off{opacity:.35;text-decoration:line-through}' +
      '.cg-series .cg-legend i{display:inline-block;width:16px;height:0;margin-right:5px;vertical-align:3px}' +
      '.cg-series .cg-help{color:#555;font-size:90%}' +
      '.cg-readout{border-top:1px solid #ccc;margin-top:6px;padding-top:4px;font-size:90%;min-height:3em}' +
      '.cg-readout table{margin:0}.cg-readout td,.cg-readout th{padding:1px 10px 1px 0;text-align:left;border:none}');
  }
)JS";

const char* const kBody = R"JS(  // Unpack: the times, each curve's kept indices and levels (series_explorer.h).
  var T = [];
  if (D.time.ts) T = D.time.ts;
  else for (var q = 0; q < D.time.n; ++q) T.push(D.time.t0 + q * D.time.dt);
  var DIG = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';
  function curve(c) {
    var t = [], v = [], k = 0;
    for (var j = 0; j + 2 < c.v.length; j += 3) {
      if (c.v[j] === '.') { v.push(null); continue; }
      var l = DIG.indexOf(c.v[j]) * 4096 + DIG.indexOf(c.v[j + 1]) * 64 + DIG.indexOf(c.v[j + 2]);
      v.push((l / 262143 * 2 - 1) * c.s);
    }
    if (c.i === undefined) t = T.slice(0, v.length);
    else c.i.split(',').forEach(function (d, j) { k = j ? k + Number(d) : Number(d); t.push(T[k]); });
    return {t: t, v: v};
  }
  var legend = {};
  D.legend.forEach(function (e) { legend[e.key] = e; });
  D.panels.forEach(function (p) {
    p.traces.forEach(function (tr) { tr.c = curve(tr.y); if (tr.hi) tr.h = curve(tr.hi); });
  });
  function shown(key) { return legend[key] && !legend[key].hidden; }
  // The first index of c with time >= t.
  function from(c, t) {
    var lo = 0, hi = c.t.length;
    while (lo < hi) { var m = (lo + hi) >> 1; if (c.t[m] < t) lo = m + 1; else hi = m; }
    return lo;
  }
  // The drawn curve's value at t: linear between its points; null outside it or in a gap.
  function at(c, t) {
    var n = c.t.length;
    if (!n || t < c.t[0] || t > c.t[n - 1]) return null;
    var hi = Math.max(1, Math.min(n - 1, from(c, t))), lo = hi - 1;
    if (n === 1) return c.v[0];
    if (c.t[hi] === t) return c.v[hi];
    var a = c.v[lo], b = c.v[hi];
    if (a === null || b === null) return null;
    return a + (t - c.t[lo]) / (c.t[hi] - c.t[lo]) * (b - a);
  }

  var home = [T.length ? T[0] : 0, T.length ? T[T.length - 1] : 1];
  if (!(home[1] > home[0])) home = [home[0], home[0] + 1];
  var minSpan = (home[1] - home[0]) / 1e4, view = home.slice();
  var W = 900, H = 150, L = 78, R = W - 14, TOP = 20, B = H - 20;
  function r1(v) { return Math.round(v * 10) / 10; }
  function X(t) { return L + (t - view[0]) / (view[1] - view[0]) * (R - L); }
  // A tic label with the digits its step needs.
  function lab(v, step) {
    var d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return d > 6 || Math.abs(v) >= 1e5 ? fmt(v) : v.toFixed(d);
  }
  function num(v) { return v === null ? 'n/a' : String(Number(v.toPrecision(4))); }
  function unit(p) { return p.unit ? ' ' + p.unit : ''; }

  var box = h('div', {'class': 'cg-box'}, root);
  if (D.title) h('div', {'class': 'cg-title'}, box, D.title);
  var tools = h('div', {'class': 'cg-tools'}, box);
  var legendBox = h('div', {'class': 'cg-legend'}, box);
  var clipId = root.id + '-clip';
  var panels = D.panels.map(function (p, i) {
    var last = i === D.panels.length - 1, hh = H + (last ? 16 : 0);
    var svg = el('svg', {width: W, height: hh, viewBox: '0 0 ' + W + ' ' + hh, 'class': 'cg-panel', 'data-panel': p.key,
                         'data-plot': L + ' ' + R + ' ' + W,
                         'font-family': 'DejaVu Sans, Helvetica, Arial, sans-serif', 'font-size': 11}, box);
    el('rect', {x: L, y: TOP, width: R - L, height: B - TOP}, el('clipPath', {id: clipId + i}, el('defs', {}, svg)));
    return {p: p, svg: svg, layer: el('g', {}, svg), cursor: null, clip: 'url(#' + clipId + i + ')', last: last};
  });
  h('div', {'class': 'cg-help'}, box, 'Wheel over a panel or +/-: zoom the time axis (every panel follows); drag: pan; ' +
    'double-click or "reset": the whole run. Click a legend entry to hide or show its series; hover over a panel to ' +
    'read each visible series at that time below, click to pin the time. ' + (D.help || ''));
  var ro = h('div', {'class': 'cg-readout', 'data-role': 'readout'}, box);
  var pin = null, hover = null, drag = null, moved = false;

  function yfit(p) {
    var lo = Infinity, hi = -Infinity;
    function add(v) { if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
    function scan(c) {
      add(at(c, view[0]));
      add(at(c, view[1]));
      for (var i = from(c, view[0]); i < c.t.length && c.t[i] <= view[1]; ++i) add(c.v[i]);
    }
    p.traces.forEach(function (tr) { if (shown(tr.key)) { scan(tr.c); if (tr.h) scan(tr.h); } });
    if (p.L !== null && shown(p.lk)) { add(p.L); add(-p.L); }
    if (!(lo <= hi)) { lo = -1; hi = 1; }
    var pad = hi > lo ? 0.05 * (hi - lo) : (Math.abs(lo) || 1) * 0.1;
    return [lo - pad, hi + pad];
  }
  // The indices of c to draw: those in view and one on each side.
  function span(c) {
    return [Math.max(0, from(c, view[0]) - 1), Math.min(c.t.length, from(c, view[1]) + 1)];
  }
  function drawPanel(P) {
    var p = P.p, layer = P.layer, y = yfit(p);
    while (layer.firstChild) layer.removeChild(layer.firstChild);
    function Y(v) { return B - (v - y[0]) / (y[1] - y[0]) * (B - TOP); }
    P.svg.setAttribute('data-view', view[0] + ' ' + view[1]);
    P.svg.setAttribute('data-y', y[0] + ' ' + y[1]);
    var grid = el('g', {stroke: '#e3e3e3'}, layer), labels = el('g', {fill: '#333'}, layer);
    var tt = linTics(view[0], view[1]), ts = tt.length > 1 ? tt[1] - tt[0] : view[1] - view[0];
    tt.forEach(function (v) {
      var x = r1(X(v));
      el('line', {x1: x, x2: x, y1: TOP, y2: B}, grid);
      el('text', {x: x, y: B + 13, 'text-anchor': 'middle'}, labels, lab(v, ts));
    });
    var yt = linTics(y[0], y[1]), ys = yt.length > 1 ? yt[1] - yt[0] : y[1] - y[0];
    yt.forEach(function (v) {
      var yy = r1(Y(v));
      el('line', {x1: L, x2: R, y1: yy, y2: yy}, grid);
      el('text', {x: L - 5, y: yy + 4, 'text-anchor': 'end'}, labels, lab(v, ys));
    });
    el('text', {x: L, y: 14, 'font-size': 12}, layer, p.title);
    if (P.last) el('text', {x: (L + R) / 2, y: H + 10, 'text-anchor': 'middle'}, layer, D.tl);
    // Bands first, then the limits, then the lines (the first legend entry on top).
    var order = D.legend.filter(function (e) { return e.style === 'band'; })
      .concat(D.legend.filter(function (e) { return e.style === 'limits'; }))
      .concat(D.legend.filter(function (e) { return e.style === 'line' || e.style === 'dashed'; }).reverse());
    order.forEach(function (e) {
      var trs = p.traces.filter(function (tr) { return tr.key === e.key; });
      var lim = e.style === 'limits' && p.lk === e.key && p.L !== null;
      if (!trs.length && !lim) return;
      var g = el('g', {'data-series-group': e.key, 'clip-path': P.clip}, layer);
      if (e.hidden) { g.setAttribute('style', 'display:none'); g.setAttribute('data-hidden', '1'); return; }
      if (lim) {
        [p.L, -p.L].forEach(function (v) {
          el('line', {x1: L, x2: R, y1: r1(Y(v)), y2: r1(Y(v)), stroke: e.colour, 'stroke-dasharray': '5,3'}, g);
        });
      }
      trs.forEach(function (tr) {
        var c = tr.c, s = span(c), i, d = '', pen = false;
        if (tr.h) {
          // A polygon per stretch without a gap: the upper edge, then the lower back.
          var run = [];
          var flush = function () {
            if (run.length > 1) {
              var pts = run.map(function (k) { return r1(X(c.t[k])) + ',' + r1(Y(tr.h.v[k])); });
              for (var m = run.length - 1; m >= 0; --m) pts.push(r1(X(c.t[run[m]])) + ',' + r1(Y(c.v[run[m]])));
              el('polygon', {points: pts.join(' '), fill: e.colour, 'fill-opacity': 0.8, stroke: 'none'}, g);
            }
            run = [];
          };
          for (i = s[0]; i < s[1]; ++i) {
            if (c.v[i] === null || tr.h.v[i] === null) flush();
            else run.push(i);
          }
          flush();
          return;
        }
        for (i = s[0]; i < s[1]; ++i) {
          if (c.v[i] === null) { pen = false; continue; }
          d += (pen ? ' L' : ' M') + r1(X(c.t[i])) + ',' + r1(Y(c.v[i]));
          pen = true;
        }
        if (d) {
          var path = el('path', {d: d, fill: 'none', stroke: e.colour, 'stroke-width': 1.2}, g);
          if (e.style === 'dashed') path.setAttribute('stroke-dasharray', '5,3');
        }
      });
    });
    el('rect', {x: L, y: TOP, width: R - L, height: B - TOP, fill: 'none', stroke: '#888'}, layer);
    P.cursor = el('line', {y1: TOP, y2: B, stroke: '#000', 'stroke-width': 1, style: 'display:none'}, layer);
  }
  function cursors() {
    var t = hover !== null ? hover : pin;
    panels.forEach(function (P) {
      if (!P.cursor) return;
      if (t === null || t < view[0] || t > view[1]) { P.cursor.setAttribute('style', 'display:none'); return; }
      P.cursor.setAttribute('style', '');
      P.cursor.setAttribute('x1', r1(X(t)));
      P.cursor.setAttribute('x2', r1(X(t)));
      P.cursor.setAttribute('stroke-dasharray', hover !== null && hover !== pin ? '3,3' : '');
    });
    readout(t);
  }
  function readout(t) {
    ro.textContent = '';
    if (t === null) {
      ro.removeAttribute('data-t');
      h('span', {'class': 'cg-help'}, ro, 'Hover over a panel to read its series here; click to pin the time.');
      return;
    }
    ro.setAttribute('data-t', String(t));
    h('div', {'data-role': 'readout-time'}, ro, 't = ' + String(Number(t.toPrecision(7))) + (D.tu ? ' ' + D.tu : '') +
      (pin !== null && t === pin ? ' (pinned)' : ''));
    var tab = h('table', {}, ro);
    panels.forEach(function (P) {
      var p = P.p, row = h('tr', {}, tab);
      h('th', {}, row, p.title);
      D.legend.forEach(function (e) {
        if (e.hidden) return;
        var a = {'data-readout': p.key + ' ' + e.key};
        if (e.style === 'limits') {
          if (p.lk !== e.key || p.L === null) return;
          a['data-limit'] = String(p.L);
          h('td', a, row, e.name + ': \u00b1' + num(p.L) + unit(p));
          return;
        }
        p.traces.forEach(function (tr) {
          if (tr.key !== e.key) return;
          if (tr.h) {
            var lo = at(tr.c, t), hi = at(tr.h, t);
            a['data-lo'] = String(lo);
            a['data-hi'] = String(hi);
            h('td', a, row, e.name + ': ' + num(lo) + ' .. ' + num(hi) + unit(p));
          } else {
            var v = at(tr.c, t);
            a['data-value'] = String(v);
            h('td', a, row, e.name + ': ' + num(v) + unit(p));
          }
        });
      });
    });
  }
  function draw() { panels.forEach(drawPanel); cursors(); }
  function setView(a, b) {
    var w = Math.min(Math.max(b - a, minSpan), home[1] - home[0]);
    if (a < home[0]) a = home[0];
    b = a + w;
    if (b > home[1]) { b = home[1]; a = b - w; }
    view = [a, b];
    draw();
  }
  function zoom(f, c) {
    if (c === undefined) c = (view[0] + view[1]) / 2;
    setView(c + (view[0] - c) * f, c + (view[1] - c) * f);
  }
  [['+', 'zoom-in', function () { zoom(1 / 1.5); }], ['\u2212', 'zoom-out', function () { zoom(1.5); }],
   ['reset', 'reset', function () { setView(home[0], home[1]); }]].forEach(function (b) {
    h('button', {type: 'button', 'data-role': b[1]}, tools, b[0]).addEventListener('click', b[2]);
  });
  D.legend.forEach(function (e) {
    var item = h('span', {'data-legend': e.key, 'class': e.hidden ? 'off' : '', title: 'click: hide or show'}, legendBox);
    var sw = e.style === 'band' ? 'background:' + e.colour + ';height:10px'
           : e.style === 'line' ? 'border-top:2px solid ' + e.colour : 'border-top:2px dashed ' + e.colour;
    h('i', {style: sw}, item);
    item.appendChild(document.createTextNode(e.name));
    item.addEventListener('click', function () {
      e.hidden = !e.hidden;
      item.className = e.hidden ? 'off' : '';
      draw();
    });
  });

  // The time under the pointer (the SVG may be drawn scaled), within the view.
  function timeAt(svg, ev) {
    var b = svg.getBoundingClientRect(), x = (ev.clientX - b.left) * W / (b.width || W);
    return Math.min(view[1], Math.max(view[0], view[0] + (x - L) / (R - L) * (view[1] - view[0])));
  }
  panels.forEach(function (P) {
    var svg = P.svg;
    svg.addEventListener('wheel', function (ev) {
      ev.preventDefault();
      zoom(ev.deltaY < 0 ? 1 / 1.25 : 1.25, timeAt(svg, ev));
    }, {passive: false});
    svg.addEventListener('mousedown', function (ev) {
      var b = svg.getBoundingClientRect();
      drag = {x: ev.clientX, s: W / (b.width || W), v: view.slice()};
      moved = false;
    });
    svg.addEventListener('mousemove', function (ev) {
      if (drag) return;
      hover = timeAt(svg, ev);
      cursors();
    });
    svg.addEventListener('mouseleave', function () { hover = null; cursors(); });
    svg.addEventListener('click', function (ev) {
      if (moved) return;
      pin = timeAt(svg, ev);
      hover = null;
      cursors();
    });
    svg.addEventListener('dblclick', function () { setView(home[0], home[1]); });
  });
  window.addEventListener('mousemove', function (ev) {
    if (!drag) return;
    var dx = (ev.clientX - drag.x) * drag.s;
    if (Math.abs(dx) > 3) moved = true;
    if (!moved) return;
    var dt = dx / (R - L) * (drag.v[1] - drag.v[0]);
    setView(drag.v[0] - dt, drag.v[1] - dt);
  });
  window.addEventListener('mouseup', function () { drag = null; setTimeout(function () { moved = false; }, 0); });
  draw();
  root.setAttribute('data-ready', '1');
})();
)JS";

}  // namespace

const std::string& SeriesScript() {
  static const std::string script =
      std::string(page_script::kOpen) + page_script::kDom + kStyle + page_script::kNumbers + kBody;
  return script;
}

}  // namespace cleggtune::internal
