// diametral report: final self-check. Marks every plot that rendered with content
// (data-plot-ok="1") and the page as loaded (body data-ok="1"); errors recorded by the
// error hook in <head> are listed in #js-errors.
(function () {
  'use strict';
  var figs = document.querySelectorAll('figure.plot');
  var good = 0;
  for (var i = 0; i < figs.length; i++) {
    var svg = figs[i].querySelector('svg');
    var ok = false;
    if (svg) {
      var shapes = svg.querySelectorAll('path, polyline, line, circle, rect').length;
      var box = svg.getBBox();
      ok = shapes > 3 && box.width > 10 && box.height > 10;
    }
    figs[i].setAttribute('data-plot-ok', ok ? '1' : '0');
    if (ok) { good++; }
  }
  // Layout facts for the browser test: page height and where the animation stage is.
  var stage = document.getElementById('anim-svg');
  if (stage) {
    var r = stage.getBoundingClientRect();
    stage.setAttribute('data-rect', [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height]
      .map(function (v) { return Math.round(v); }).join(','));
  }
  // Where the first failed check is drawn, and whether the page is wider than the window.
  var first = document.querySelector('.failed-check');
  if (first) {
    var f = first.getBoundingClientRect();
    first.setAttribute('data-rect', [f.left + window.scrollX, f.top + window.scrollY, f.width, f.height]
      .map(function (v) { return Math.round(v); }).join(','));
  }
  document.body.setAttribute('data-scroll-width', String(document.documentElement.scrollWidth));
  document.body.setAttribute('data-client-width', String(document.documentElement.clientWidth));
  document.body.setAttribute('data-page-height', String(Math.ceil(document.documentElement.scrollHeight)));
  // Whether each table fits its box: the box does not scroll sideways and no cell's content
  // is cut.
  var tables = document.querySelectorAll('table');
  for (var k = 0; k < tables.length; k++) {
    var box = tables[k].parentElement;
    var fits = box.scrollWidth <= box.clientWidth + 1;
    var cells = tables[k].querySelectorAll('td, th');
    for (var c = 0; c < cells.length && fits; c++) {
      if (cells[c].scrollWidth > cells[c].clientWidth + 1) { fits = false; }
    }
    tables[k].setAttribute('data-fits', fits ? '1' : '0');
  }
  document.body.setAttribute('data-plots', String(figs.length));
  document.body.setAttribute('data-plots-ok', String(good));
  document.body.setAttribute('data-ok', '1');
}());
