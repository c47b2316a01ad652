# Reference values for evakit's statistics tests (tests/stats/).
#
# Run from the repository root:   Rscript tests/reference/make_stats_reference.R
# Made with R 4.2 (base R only: stats::wilcox.test, stats::friedman.test, stats::p.adjust,
# stats::binom.test, stats::quantile). Writes, next to this script:
#   wilcoxon_inputs.csv   dataset, i, x, y            (paired samples, NA = missing answer)
#   wilcoxon_results.csv  dataset, V, p, exact, ...   wilcox.test(x, y, paired = TRUE)
#   friedman_inputs.csv   dataset, block, treatment, value
#   friedman_results.csv  dataset, n, k, statistic, df, p   friedman.test(matrix)
#   analysis_responses.csv  a long-format study (participant, scenario, condition, item, response)
#   analysis_friedman.csv / analysis_wilcoxon.csv  the per-cell tests R computes on it
#   misc_results.csv      p.adjust (holm), binom.test, quantile type 7 checks
# Numbers are written with 17 significant digits.

out_dir <- local({
  args <- commandArgs(trailingOnly = FALSE)
  f <- sub("^--file=", "", args[grep("^--file=", args)])
  if (length(f)) dirname(normalizePath(f)) else "tests/reference"
})
fmt <- function(v) ifelse(is.na(v), "NA", trimws(formatC(v, digits = 17, format = "g")))
write_fixture <- function(df, name) {
  for (j in seq_along(df)) if (is.numeric(df[[j]])) df[[j]] <- fmt(df[[j]])
  write.csv(df, file.path(out_dir, name), row.names = FALSE, quote = FALSE)
}

set.seed(20190801)
likert <- function(n, shift = 0) pmin(7, pmax(1, round(4 + shift + rnorm(n, sd = 1.6))))

# ------------------------------------------------------------------ Wilcoxon data sets
sets <- list()
add <- function(name, x, y) sets[[name]] <<- list(x = x, y = y)
for (n in c(1, 2, 3, 5, 8, 12, 20, 30, 40, 49)) {          # exact path: untied, no zeros
  x <- round(rnorm(n), 6); y <- round(rnorm(n, 0.4), 6)
  add(sprintf("exact_n%02d", n), x, y)
}
add("exact_n25_extreme", seq(1.5, 25.5, 1) + 0.001 * (1:25), rep(0, 25))  # tiny p (all positive)
add("exact_n20_allneg", rep(0, 20), (1:20) / 7)
add("exact_n49_shift", round(rnorm(49, 1.2), 6), round(rnorm(49), 6))
for (n in c(50, 51, 60, 120)) {                              # normal path, no ties
  add(sprintf("normal_n%03d", n), round(rnorm(n, 0.3), 6), round(rnorm(n), 6))
}
for (n in c(5, 10, 24, 30, 48, 60, 100)) {                   # Likert: ties and zeros
  add(sprintf("likert_n%03d", n), likert(n, 0.6), likert(n))
}
add("ties_nozero_n10", c(3, 3, 5, 5, 5, 2, 7, 7, 1, 4), c(1, 1, 2, 2, 2, 4, 1, 2, 2, 2))
add("zeros_noties_n8", c(1, 2, 3, 4, 5, 6, 7, 8), c(1, 0.5, 1.25, 0, 9.5, 6, 0.375, 1.5))
add("one_zero_n12", c(round(rnorm(11), 6), 2), c(round(rnorm(11), 6), 2))
x <- likert(40, 0.8); y <- likert(40); x[c(3, 9, 17)] <- NA; y[c(5, 17, 30)] <- NA
add("likert_na_n40", x, y)
x <- round(rnorm(30), 6); y <- round(rnorm(30), 6); x[c(2, 11)] <- NA
add("exact_na_n30", x, y)
add("all_zero_but_one", c(2, 3, 4, 5, 6), c(2, 3, 4, 5, 5))
add("strong_likert_n60", likert(60, 2.5), likert(60, -1))

win <- do.call(rbind, lapply(names(sets), function(nm) {
  s <- sets[[nm]]; data.frame(dataset = nm, i = seq_along(s$x), x = s$x, y = s$y)
}))
wres <- do.call(rbind, lapply(names(sets), function(nm) {
  s <- sets[[nm]]
  t <- suppressWarnings(wilcox.test(s$x, s$y, paired = TRUE))
  tn <- suppressWarnings(wilcox.test(s$x, s$y, paired = TRUE, exact = FALSE, correct = FALSE))
  d <- s$x - s$y; d <- d[!is.na(d) & d != 0]
  data.frame(dataset = nm, n = length(d), V = unname(t$statistic), p = t$p.value,
             exact = grepl("exact", t$method), p_nocorrect = tn$p.value, method = t$method)
}))
write_fixture(win, "wilcoxon_inputs.csv")
wres$method <- gsub(",", ";", wres$method)
write_fixture(wres, "wilcoxon_results.csv")

# ------------------------------------------------------------------ Friedman data sets
fsets <- list()
for (cfg in list(c(5, 3), c(10, 3), c(30, 3), c(60, 3), c(12, 4), c(24, 5), c(2, 3))) {
  n <- cfg[1]; k <- cfg[2]
  m <- sapply(seq_len(k), function(j) likert(n, 0.4 * (j - 1)))
  fsets[[sprintf("likert_n%02d_k%d", n, k)]] <- m
}
m <- matrix(round(rnorm(45), 6), ncol = 3); fsets[["continuous_n15_k3"]] <- m
m <- sapply(1:3, function(j) likert(30, 0.7 * (j - 1))); m[c(2, 7, 19), 1] <- NA; m[c(7, 25), 3] <- NA
fsets[["likert_na_n30_k3"]] <- m
m <- sapply(1:3, function(j) likert(30, 1.5 * (j - 1))); fsets[["strong_n30_k3"]] <- m
m <- matrix(c(4, 4, 4, 2, 2, 3, 5, 5, 5, 1, 1, 1, 6, 7, 7), ncol = 3, byrow = TRUE)
fsets[["heavy_ties_n5_k3"]] <- m

fin <- do.call(rbind, lapply(names(fsets), function(nm) {
  m <- fsets[[nm]]
  data.frame(dataset = nm, block = rep(seq_len(nrow(m)), ncol(m)),
             treatment = rep(seq_len(ncol(m)), each = nrow(m)), value = as.vector(m))
}))
fres <- do.call(rbind, lapply(names(fsets), function(nm) {
  m <- fsets[[nm]]
  t <- friedman.test(m)
  data.frame(dataset = nm, n = sum(complete.cases(m)), k = ncol(m),
             statistic = unname(t$statistic), df = unname(t$parameter), p = t$p.value)
}))
write_fixture(fin, "friedman_inputs.csv")
write_fixture(fres, "friedman_results.csv")

# ------------------------------------------------------------------ a whole small study
conds <- c("baseline", "eva-o", "eva-g")
grid <- expand.grid(participant = sprintf("P%02d", 1:30), condition = conds,
                    item = c("Q1", "Q2"), scenario = c("crossing", "garden"),
                    stringsAsFactors = FALSE)
shift <- c(baseline = 0, "eva-o" = 0.4, "eva-g" = 1.1)
grid$response <- likert(nrow(grid)) + round(shift[grid$condition])
grid$response <- pmin(7, grid$response)
grid$response[sample(nrow(grid), 12)] <- NA
grid <- grid[, c("participant", "scenario", "condition", "item", "response")]
write_fixture(grid, "analysis_responses.csv")
af <- list(); aw <- list()
for (s in c("crossing", "garden")) for (q in c("Q1", "Q2")) {
  g <- grid[grid$scenario == s & grid$item == q, ]
  w <- reshape(g[, c("participant", "condition", "response")], idvar = "participant",
               timevar = "condition", direction = "wide")
  m <- as.matrix(w[, paste0("response.", conds)])
  t <- friedman.test(m)
  af[[length(af) + 1]] <- data.frame(scenario = s, item = q, n = sum(complete.cases(m)),
                                     chi2 = unname(t$statistic), p = t$p.value)
  ps <- c()
  for (pr in list(c(1, 2), c(1, 3), c(2, 3))) {
    tt <- suppressWarnings(wilcox.test(m[, pr[1]], m[, pr[2]], paired = TRUE))
    ps <- c(ps, tt$p.value)
    aw[[length(aw) + 1]] <- data.frame(scenario = s, item = q, a = conds[pr[1]],
                                       b = conds[pr[2]], statistic = unname(tt$statistic),
                                       p = tt$p.value)
  }
  k <- length(aw)
  adj_b <- p.adjust(ps, "bonferroni"); adj_h <- p.adjust(ps, "holm")
  for (j in 1:3) { aw[[k - 3 + j]]$p_bonferroni <- adj_b[j]; aw[[k - 3 + j]]$p_holm <- adj_h[j] }
}
write_fixture(do.call(rbind, af), "analysis_friedman.csv")
write_fixture(do.call(rbind, aw), "analysis_wilcoxon.csv")

# ------------------------------------------------------------------ misc
p <- c(0.01, 0.04, 0.03, 0.005, NA, 0.2)
misc <- data.frame(check = paste0("holm_", 1:6), value = p.adjust(p, "holm"))
misc <- rbind(misc, data.frame(check = "binom_136_192_0.25_greater",
                               value = binom.test(136, 192, 0.25, alternative = "greater")$p.value))
misc <- rbind(misc, data.frame(check = "binom_136_192_0.25_two.sided",
                               value = binom.test(136, 192, 0.25)$p.value))
q <- quantile(c(1, 2, 2, 3, 5, 7, 7, 4), c(0.25, 0.5, 0.75), type = 7)
misc <- rbind(misc, data.frame(check = c("q7_25", "q7_50", "q7_75"), value = unname(q)))
for (n in c(1, 7, 10, 25, 49)) for (q in unique(round(c(0, 3, n * (n + 1) / 8, n * (n + 1) / 4,
                                                            n * (n + 1) / 3, n * (n + 1) / 2)))) {
  misc <- rbind(misc, data.frame(check = sprintf("psignrank_%d_%d", q, n), value = psignrank(q, n)))
  misc <- rbind(misc, data.frame(check = sprintf("psignrank_upper_%d_%d", q, n),
                                 value = psignrank(q, n, lower.tail = FALSE)))
}
write_fixture(misc, "misc_results.csv")
cat("R", R.version$major, ".", R.version$minor, ": wrote fixtures to", out_dir, "\n")

# ------------------------------------------------------------------ edge cases (issue 18)
# Cells R refuses or treats specially, each a participants x conditions matrix, analysed the
# two ways evakit offers: missing = "pairwise" (wilcox.test on the two columns; R drops the
# incomplete pairs) and missing = "listwise" (m[complete.cases(m), ] first). The correction
# family of a cell is its pairs; p.adjust drops the NA p-values (m = tests performed).
set.seed(20261215)
conds <- c("baseline", "eva-o", "eva-g")
ecells <- list()
same <- c(2, 5, 3, 3, 5, 5, 2, 3, 5, 5, 5, 2)              # the issue's n = 12 example
ecells[["nan_pair"]] <- cbind(same, same, c(2, 4, 4, 4, 5, 6, 3, 4, 5, 6, 6, 3))
m <- sapply(1:3, function(j) likert(12, 0.5 * (j - 1)))    # one complete participant
for (i in 2:12) m[i, 1 + (i %% 3)] <- NA
ecells[["one_block"]] <- m
m <- sapply(1:3, function(j) likert(10, 0.5 * (j - 1))); m[, 3] <- NA  # nobody has eva-g
ecells[["no_block"]] <- m
v <- likert(10); ecells[["constant"]] <- cbind(v, v, v)    # every participant constant
m <- sapply(1:3, function(j) likert(30, 0.6 * (j - 1)))    # listwise and pairwise differ
m[c(1, 4, 9, 15, 22), 1] <- NA; m[c(2, 9, 17), 2] <- NA; m[c(5, 11, 23, 28), 3] <- NA
ecells[["missing_mix"]] <- m
m <- sapply(1:3, function(j) round(rnorm(60, 0.3 * (j - 1)), 6))  # n >= 50, no ties
m[c(3, 40), 2] <- NA
ecells[["large_n"]] <- m

elong <- do.call(rbind, lapply(names(ecells), function(nm) {
  m <- ecells[[nm]]
  data.frame(participant = sprintf("P%02d", rep(seq_len(nrow(m)), 3)), scenario = "edge",
             condition = rep(conds, each = nrow(m)), item = nm, response = as.vector(m))
}))
write_fixture(elong, "edge_responses.csv")

catch <- function(expr) {
  warns <- character()
  val <- withCallingHandlers(
    tryCatch(expr, error = function(e) structure(conditionMessage(e), class = "r_error")),
    warning = function(w) { warns <<- c(warns, conditionMessage(w)); invokeRestart("muffleWarning") })
  list(value = val, warnings = paste(unique(warns), collapse = "; "))
}
ef <- list(); ew <- list()
for (nm in names(ecells)) {
  m <- ecells[[nm]]
  t <- catch(friedman.test(m))
  err <- if (inherits(t$value, "r_error")) unclass(t$value) else ""
  ef[[nm]] <- data.frame(item = nm, n = sum(complete.cases(m)),
                         chi2 = if (nzchar(err)) NA else unname(t$value$statistic),
                         p = if (nzchar(err)) NA else t$value$p.value, r_error = err)
  for (missing in c("pairwise", "listwise")) {
    mm <- if (missing == "listwise") m[complete.cases(m), , drop = FALSE] else m
    rows <- list()
    for (pr in list(c(1, 2), c(1, 3), c(2, 3))) {
      x <- mm[, pr[1]]; y <- mm[, pr[2]]
      t <- catch(wilcox.test(x, y, paired = TRUE))
      err <- if (inherits(t$value, "r_error")) unclass(t$value) else ""
      d <- x - y; d <- d[!is.na(d)]
      rows[[length(rows) + 1]] <- data.frame(
        item = nm, missing = missing, a = conds[pr[1]], b = conds[pr[2]], pairs = length(d),
        n = sum(d != 0), V = if (nzchar(err)) NA else unname(t$value$statistic),
        p = if (nzchar(err)) NA else t$value$p.value, r_error = err, r_warning = t$warnings)
    }
    rows <- do.call(rbind, rows)
    rows$p_bonferroni <- p.adjust(rows$p, "bonferroni")
    rows$p_holm <- p.adjust(rows$p, "holm")
    rows$m <- sum(!is.na(rows$p))
    ew[[length(ew) + 1]] <- rows
  }
}
ef <- do.call(rbind, ef); ew <- do.call(rbind, ew)
ef$r_error <- gsub(",", ";", ef$r_error); ew$r_error <- gsub(",", ";", ew$r_error)
write_fixture(ef, "edge_friedman.csv")
write_fixture(ew, "edge_wilcoxon.csv")

# ------------------------------------------------------------------ identification task
# Chance and the confusion axes come from the emotion list, not from the answers: in
# "never_neutral" no one answers neutral, in "never_shown_sad" sad is never shown.
emos <- c("happy", "angry", "sad", "neutral")
iset <- list()
desired <- rep(emos, each = 12)
resp <- desired; resp[c(2, 5, 14, 20, 21, 40)] <- c("angry", "sad", "happy", "sad", "happy", "sad")
resp[resp == "neutral"] <- sample(c("happy", "angry", "sad"), sum(resp == "neutral"), TRUE)
iset[["never_neutral"]] <- data.frame(emotion = desired, response = resp)
desired <- rep(c("happy", "angry", "neutral"), each = 10)
resp <- desired; resp[c(3, 12, 13, 25)] <- c("sad", "neutral", "happy", "sad")
iset[["never_shown_sad"]] <- data.frame(emotion = desired, response = resp)
iin <- do.call(rbind, lapply(names(iset), function(nm) {
  d <- iset[[nm]]
  data.frame(dataset = nm, participant = sprintf("P%02d", seq_len(nrow(d))),
             agent = seq_len(nrow(d)), emotion = d$emotion, response = d$response)
}))
write_fixture(iin, "identification_inputs.csv")
ires <- list()
for (nm in names(iset)) {
  d <- iset[[nm]]
  tab <- table(factor(d$emotion, levels = emos), factor(d$response, levels = emos))
  total <- sum(tab); correct <- sum(diag(tab))
  po <- correct / total; pe <- sum(rowSums(tab) * colSums(tab)) / total^2
  chance <- 1 / length(emos)
  ires[[nm]] <- data.frame(
    dataset = nm, check = c("n", "correct", "chance", "kappa", "binom_greater", "binom_two.sided",
                            paste0("count_", rep(emos, each = 4), "_", rep(emos, 4))),
    value = c(total, correct, chance, (po - pe) / (1 - pe),
              binom.test(correct, total, chance, alternative = "greater")$p.value,
              binom.test(correct, total, chance, alternative = "two.sided")$p.value,
              as.vector(t(tab))))
}
write_fixture(do.call(rbind, ires), "identification_results.csv")
cat("R", R.version$major, ".", R.version$minor, ": wrote edge and identification fixtures\n")
